// fogscreen: the exhibit runtime's command-line entry point. Sub-commands are in cmd_*.cpp.
#include <algorithm>
#include <cstdio>
#include <exception>

#include "command.hpp"
#include "fog/core/log.hpp"

namespace fog::app {
std::vector<CommandInfo>& command_registry() {
  static std::vector<CommandInfo> registry;
  return registry;
}
}  // namespace fog::app

int main(int argc, char** argv) {
  CLI::App app{"fogscreen - runtime for interactive walk-through FogScreen exhibits"};
  app.require_subcommand(1);
  std::string log_level = "info";
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error")->capture_default_str();

  auto& registry = fog::app::command_registry();
  std::sort(registry.begin(), registry.end(), [](auto& a, auto& b) { return a.name < b.name; });
  std::vector<std::pair<CLI::App*, std::function<int()>>> commands;
  for (auto& info : registry) {
    CLI::App* sub = app.add_subcommand(info.name, info.summary);
    commands.emplace_back(sub, info.setup(*sub));
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  fog::init_logging({.level = log_level});
  try {
    for (auto& [sub, run] : commands) {
      if (sub->parsed()) return run();
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fogscreen: error: %s\n", e.what());
    return 1;
  }
  return 2;
}
