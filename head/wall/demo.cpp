#include "head/wall/demo.hpp"

#include <cstdio>
#include <iostream>

#include "head/wall/local_wall.hpp"
#include "head/wall/run_command.hpp"

namespace voltune {

int run_demo(const std::string& out_dir) {
  const std::string wall_path = find_config("local-5x1.json");
  const std::string script_path = find_config("demo-session.json");
  auto wall = load_wall_config(wall_path);
  if (!wall) {
    std::cerr << "voltune-head --demo: " << wall.error().message << "\n";
    return 2;
  }
  auto script = load_session_script(script_path);
  if (!script) {
    std::cerr << "voltune-head --demo: " << script.error().message << "\n";
    return 2;
  }
  LocalWallOptions options;
  options.log_dir = out_dir + "/logs";
  auto daemons = LocalWall::start(wall_path, *wall, options);
  if (!daemons) {
    std::cerr << "voltune-head --demo: " << daemons.error().message << "\n";
    return 1;
  }
  std::printf("voltune-head: started %zu display daemons of %s (logs in %s)\n", wall->nodes.size(),
              wall->name.c_str(), options.log_dir.c_str());
  RunOptions run;
  run.out_dir = out_dir;
  run.quit_nodes = true;
  run.overwrite = true;  // out/demo is the demo's to regenerate
  run.wall_path = wall_path;
  const int rc = run_session(*wall, *script, run);
  return rc;  // ~LocalWall reaps the daemons (they got quit)
}

}  // namespace voltune
