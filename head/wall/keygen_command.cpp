#include "head/wall/keygen_command.hpp"

#include <filesystem>
#include <fstream>
#include <iostream>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/atomic_file.hpp"
#include "common/net/curve.hpp"
#include "common/wall_config.hpp"

namespace voltune {

CLI::App* add_keygen_command(CLI::App& app, KeygenOptions& o) {
  CLI::App* cmd = app.add_subcommand("keygen", "Generate CURVE keys for a wall (secure the head and its nodes)");
  cmd->add_option("--wall", o.wall, "Wall configuration to secure")->required();
  cmd->add_option("--dir", o.dir, "Folder for the secret-key files")->required();
  cmd->add_option("--out", o.out, "The secured wall configuration to write")->required();
  cmd->add_flag("--force", o.force,
                "Replace key files and --out that exist (every node then needs its new key)");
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
  // Keys in use are not replaced by accident: a second run would lock every
  // node out until each got its new file.
  if (!o.force) {
    std::vector<std::string> there;
    if (std::filesystem::exists(o.out)) there.push_back(o.out);
    std::vector<std::string> names = {"head"};
    for (const auto& n : wall->nodes) names.push_back(n.id);
    for (const auto& name : names) {
      const auto p = std::filesystem::path(o.dir) / (name + ".secret");
      if (std::filesystem::exists(p)) there.push_back(p.string());
    }
    if (!there.empty()) {
      std::string list;
      for (const auto& t : there) list += (list.empty() ? "" : ", ") + t;
      std::cerr << "voltune-head keygen: " << list << " exist(s): not replaced (pass --force to make new keys; "
                << "every node then needs its new .secret file)\n";
      return 2;
    }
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
  if (auto s = write_file_atomically(o.out, to_json(*wall).dump(2) + "\n"); !s) {
    std::cerr << "voltune-head keygen: " << s.error().message << "\n";
    return 1;
  }
  std::cout << "voltune-head: wrote " << o.out << " and the secret keys in " << o.dir
            << " (give each node only its own .secret file)\n";
  return 0;
}

}  // namespace voltune
