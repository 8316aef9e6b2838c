#include "head/wall/keygen_command.hpp"

#include <filesystem>
#include <fstream>
#include <iostream>

#include <nlohmann/json.hpp>

#include "common/net/curve.hpp"
#include "common/wall_config.hpp"

namespace voltune {

CLI::App* add_keygen_command(CLI::App& app, KeygenOptions& o) {
  CLI::App* cmd = app.add_subcommand("keygen", "Generate CURVE keys for a wall (secure the head and its nodes)");
  cmd->add_option("--wall", o.wall, "Wall configuration to secure")->required();
  cmd->add_option("--dir", o.dir, "Folder for the secret-key files")->required();
  cmd->add_option("--out", o.out, "The secured wall configuration to write")->required();
  return cmd;
}

int run_keygen(const KeygenOptions& o) {
  if (!net::curve_available()) {
    std::cerr << "voltune-head keygen: this libzmq has no CURVE support\n";
    return 1;
  }
  auto wall = load_wall_config(o.wall);
  if (!wall) {
    std::cerr << "voltune-head keygen: " << wall.error().message << "\n";
    return 2;
  }
  std::error_code ec;
  std::filesystem::create_directories(o.dir, ec);
  const auto out_dir = std::filesystem::absolute(o.out).parent_path();
  const auto keygen = [&](const std::string& name) -> Result<CurveKeys> {
    const auto [pub, sec] = net::generate_keypair();
    const auto path = std::filesystem::absolute(std::filesystem::path(o.dir) / (name + ".secret"));
    if (auto s = net::write_secret_key(path.string(), sec); !s) return s.error();
    return CurveKeys{pub, std::filesystem::relative(path, out_dir).string()};
  };
  auto head = keygen("head");
  if (!head) {
    std::cerr << "voltune-head keygen: " << head.error().message << "\n";
    return 1;
  }
  wall->head.curve = *head;
  std::cout << "head: " << head->public_key << "\n";
  for (auto& n : wall->nodes) {
    auto keys = keygen(n.id);
    if (!keys) {
      std::cerr << "voltune-head keygen: " << keys.error().message << "\n";
      return 1;
    }
    n.curve = *keys;
    std::cout << n.id << ": " << keys->public_key << "\n";
  }
  std::ofstream(o.out) << to_json(*wall).dump(2) << "\n";
  std::cout << "voltune-head: wrote " << o.out << " and the secret keys in " << o.dir
            << " (give each node only its own .secret file)\n";
  return 0;
}

}  // namespace voltune
