// Sub-command registry of the `fogscreen` app and the checks its option declarations share. Each
// sub-command lives in its own cmd_<name>.cpp and registers itself at static-initialisation time
// into the registry of the image it is linked into: the `fogscreen` executable itself (the light
// commands) or one of the command modules that main.cpp loads only when one of theirs is named
// (docs/architecture.md, "Apps"; conventions in docs/cli.md).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace fog::app {

// Process exit codes shared by every sub-command (docs/cli.md). Commands add their own from 3 up.
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailed = 1;  // the work failed (unreadable file, device error, ...)
inline constexpr int kExitUsage = 2;   // the command line was wrong; nothing was done

// `setup` declares the sub-command's options on `sub` and returns the function that runs it
// (returning the process exit code) once arguments are parsed.
using CommandSetup = std::function<std::function<int()>(CLI::App& sub)>;

struct CommandInfo {
  std::string name;
  std::string summary;
  CommandSetup setup;
};

// The commands linked into this image (executable or module), in registration order. Not
// thread-safe; filled before main() or during dlopen().
std::vector<CommandInfo>& command_registry();

struct RegisterCommand {
  RegisterCommand(std::string name, std::string summary, CommandSetup setup) {
    command_registry().push_back({std::move(name), std::move(summary), std::move(setup)});
  }
};

// Checks for option declarations (`->check(...)`): they run while the command line is parsed, so
// a bad value is a usage error (exit 2) naming the option before any work starts.
// A finite number (no nan, inf).
const CLI::Validator& finite();
// A finite number in [lo, hi].
CLI::Validator finite_range(double lo, double hi);
// A TCP/UDP port, 1..65535.
const CLI::Validator& port();
// HOST:PORT (IPv6 in brackets) with a port of 1..65535; the host is not resolved here.
const CLI::Validator& host_port();
// A file that can be created or replaced: its folder exists and is writable, and it is not a
// folder itself.
const CLI::Validator& writable_file();
// A folder that exists and is writable, or can be created (its nearest existing parent is).
const CLI::Validator& writable_dir();

}  // namespace fog::app

// FOG_COMMAND(info, "info", "Describe model files", [](CLI::App& sub) { ...; return [=]{ return 0; }; });
// Variadic so that a lambda with commas (captures, template arguments) needs no extra parentheses.
#define FOG_COMMAND(ident, name, summary, ...) \
  static const ::fog::app::RegisterCommand fog_command_##ident(name, summary, __VA_ARGS__)
