// headcast: the command-line tool (offline reconstruction, tracking, database, and the
// gRPC client commands). Subcommands register themselves; see command_registry.h.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>

#include "client/command_registry.h"
#include "core/common/error.h"

namespace headcast::cli {
std::vector<CommandSetup>& command_setups() {
  static std::vector<CommandSetup> setups;
  return setups;
}
}  // namespace headcast::cli

int main(int argc, char** argv) {
  CLI::App app{"headcast: a recognisable, textured, rig-ready 3D head from a camera"};
  app.require_subcommand(1);
  for (const auto& setup : headcast::cli::command_setups()) setup(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const headcast::Error& e) {
    std::fprintf(stderr, "headcast: error: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "headcast: internal error: %s\n", e.what());
    return 3;
  }
  return 0;
}
