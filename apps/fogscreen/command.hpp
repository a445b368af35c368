// Sub-command registry of the `fogscreen` app. Each sub-command lives in its own cmd_<name>.cpp and
// registers itself at static-initialisation time, so main.cpp stays a thin dispatcher and modules
// add commands without touching each other's files.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace fog::app {

// `setup` declares the sub-command's options on `sub` and returns the function that runs it
// (returning the process exit code) once arguments are parsed.
using CommandSetup = std::function<std::function<int()>(CLI::App& sub)>;

struct CommandInfo {
  std::string name;
  std::string summary;
  CommandSetup setup;
};

std::vector<CommandInfo>& command_registry();

struct RegisterCommand {
  RegisterCommand(std::string name, std::string summary, CommandSetup setup) {
    command_registry().push_back({std::move(name), std::move(summary), std::move(setup)});
  }
};

}  // namespace fog::app

// FOG_COMMAND(info, "info", "Describe model files", [](CLI::App& sub) { ...; return [=]{ return 0; }; });
// Variadic so that a lambda with commas (captures, template arguments) needs no extra parentheses.
#define FOG_COMMAND(ident, name, summary, ...) \
  static const ::fog::app::RegisterCommand fog_command_##ident(name, summary, __VA_ARGS__)
