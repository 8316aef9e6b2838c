#pragma once
// `voltune-head --demo`: the local five-projector wall on this machine. Starts
// configs/local-5x1.json's daemons, runs configs/demo-session.json (the jet),
// writes `out_dir`, and stops the daemons again.
#include <string>

namespace voltune {

int run_demo(const std::string& out_dir);

}  // namespace voltune
