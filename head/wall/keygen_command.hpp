#pragma once
// `voltune-head keygen`: CURVE keys for a wall. Writes one secret-key file
// per peer (head and every node, owner-readable only) into a folder and a
// copy of the wall file with the public keys and secret-file paths filled
// in. Deploy each node's secret file to that node only.
#include <string>

#include <CLI/CLI.hpp>

namespace voltune {

struct KeygenOptions {
  std::string wall;     // input wall file
  std::string dir;      // where the secret keys go
  std::string out;      // the secured wall file
  bool force = false;   // replace existing key files and --out
};

CLI::App* add_keygen_command(CLI::App& app, KeygenOptions& options);
int run_keygen(const KeygenOptions& options);

}  // namespace voltune
