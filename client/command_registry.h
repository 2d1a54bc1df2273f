#pragma once
// Each subcommand of `headcast` lives in its own file under client/commands/ and
// registers itself with a file-scope CommandRegistrar, so adding a command never
// touches main.cpp. The callback adds a CLI11 subcommand and its handler; a handler
// reports user errors by throwing headcast::Error (printed as one line, exit 1).
#include <functional>
#include <vector>

namespace CLI {
class App;
}

namespace headcast::cli {

using CommandSetup = std::function<void(CLI::App& app)>;

std::vector<CommandSetup>& command_setups();

struct CommandRegistrar {
  explicit CommandRegistrar(CommandSetup setup) { command_setups().push_back(std::move(setup)); }
};

}  // namespace headcast::cli
