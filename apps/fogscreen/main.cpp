// fogscreen: the exhibit runtime's command-line entry point. It finds the sub-command in argv
// before building any parser, loads the module holding it when it is not linked in (modules.hpp),
// and parses only that command's options. Conventions (did-you-mean, help, exit codes): docs/cli.md.
#include <algorithm>
#include <cctype>
#include <cstdio>
#include <exception>
#include <optional>
#include <string>
#include <vector>

#include "command.hpp"
#include "fog/core/log.hpp"
#include "fog/core/strings.hpp"
#include "modules.hpp"

namespace {

using fog::app::kExitFailed;
using fog::app::kExitOk;
using fog::app::kExitUsage;

const std::vector<std::string> kLogLevels = {"trace", "debug", "info", "warn", "error", "off"};
const std::vector<std::string> kGlobalOptions = {"--log-level", "--help", "-h", "--version"};

std::vector<std::string> command_names() {
  std::vector<std::string> names;
  for (const auto& p : fog::app::command_places()) names.emplace_back(p.name);
  return names;
}

std::string joined_command_names() {
  std::string out;
  for (const auto& n : command_names()) out += (out.empty() ? "" : ", ") + n;
  return out;
}

// "; did you mean 'x'?" or "".
std::string suggestion(const std::string& word, const std::vector<std::string>& candidates) {
  auto best = fog::did_you_mean(word, candidates);
  return best ? "; did you mean '" + *best + "'?" : "";
}

int usage_error(const std::string& message, const std::string& hint = "Run 'fogscreen help' for the commands.") {
  std::fprintf(stderr, "fogscreen: error: %s\n%s\n", message.c_str(), hint.c_str());
  return kExitUsage;
}

// The overview: every command with its summary. Summaries come from the registries, so every
// module is loaded; one that cannot be loaded is listed with the reason.
int print_overview() {
  std::printf(
      "fogscreen %s - runtime for interactive walk-through FogScreen exhibits\n\n"
      "Usage: fogscreen [--log-level LEVEL] COMMAND [OPTIONS] [ARGS]\n"
      "       fogscreen help [COMMAND]    (or COMMAND --help)\n"
      "       fogscreen --version\n\nCommands:\n",
      FOG_VERSION);
  for (const auto& place : fog::app::command_places()) {
    std::string summary;
    if (auto commands = fog::app::commands_of(place); !commands) {
      summary = "(unavailable: " + commands.error().message + ")";
    } else {
      for (const auto& c : **commands) {
        if (c.name == place.name) summary = c.summary;
      }
    }
    std::printf("  %-22s %s\n", std::string(place.name).c_str(), summary.c_str());
  }
  std::printf(
      "\nOptions before COMMAND:\n"
      "  --log-level LEVEL      trace, debug, info, warn, error, off (default info)\n"
      "  -h, --help             this overview\n"
      "  --version              the version\n\n"
      "Exit codes: 0 done, 1 failed, 2 usage error (nothing was done), 3 and up per command "
      "(docs/cli.md).\n");
  return kExitOk;
}

// An option the command does not declare, before CLI11 sees the line (it would report a missing
// required option first). Values that start with '-' are taken for numbers ("-0.5") or "-".
std::optional<std::string> unknown_option(const CLI::App& sub, const std::vector<std::string>& args) {
  for (const auto& arg : args) {
    if (arg == "--") break;
    if (arg.size() < 2 || arg[0] != '-') continue;
    if (std::isdigit(static_cast<unsigned char>(arg[1])) || arg[1] == '.') continue;
    const std::string name = arg[1] == '-' ? arg.substr(0, arg.find('=')) : arg.substr(0, 2);
    if (name == "--help" || name == "-h" || sub.get_option_no_throw(name)) continue;
    std::vector<std::string> known;
    for (const CLI::Option* o : sub.get_options()) {
      for (const auto& l : o->get_lnames()) known.push_back("--" + l);
    }
    return "unknown option '" + name + "'" + suggestion(name, known);
  }
  return std::nullopt;
}

// "--up-axis -y": a value that starts with '-' but is none of the command's options goes with the
// option before it when that option takes a value (CLI11 would take "-y" for an unknown flag).
std::vector<std::string> join_dash_values(const CLI::App& sub, std::vector<std::string> args) {
  std::vector<std::string> out;
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "--") {
      out.insert(out.end(), args.begin() + static_cast<std::ptrdiff_t>(i), args.end());
      break;
    }
    const CLI::Option* o = a.size() > 2 && a.rfind("--", 0) == 0 && a.find('=') == std::string::npos
                               ? sub.get_option_no_throw(a)
                               : nullptr;
    if (o && o->get_items_expected_min() >= 1 && i + 1 < args.size()) {
      const std::string& next = args[i + 1];
      const bool dash_value =
          next.size() >= 2 && next[0] == '-' && next != "--" &&
          !sub.get_option_no_throw(next[1] == '-' ? next.substr(0, next.find('=')) : next.substr(0, 2));
      if (dash_value) {
        out.push_back(a + "=" + next);
        ++i;
        continue;
      }
    }
    out.push_back(a);
  }
  return out;
}

int run_command(const fog::app::CommandPlace& place, const std::string& log_level,
                const std::vector<std::string>& given_args, bool help_only) {
  const std::string name(place.name);
  auto commands = fog::app::commands_of(place);
  if (!commands) {
    std::fprintf(stderr, "fogscreen %s: %s\n", name.c_str(), commands.error().message.c_str());
    return kExitFailed;
  }
  const fog::app::CommandInfo* info = nullptr;
  for (const auto& c : **commands) {
    if (c.name == name) info = &c;
  }
  if (!info) {
    std::fprintf(stderr, "fogscreen %s: its module does not register it (a build error)\n", name.c_str());
    return kExitFailed;
  }
  CLI::App app{"fogscreen - runtime for interactive walk-through FogScreen exhibits", "fogscreen"};
  CLI::App* sub = app.add_subcommand(name, info->summary);
  std::function<int()> run = info->setup(*sub);
  if (help_only) {
    std::printf("%s", sub->help("fogscreen").c_str());
    return kExitOk;
  }
  const std::string hint = "Run 'fogscreen help " + name + "' for its options.";
  const std::vector<std::string> args = join_dash_values(*sub, given_args);
  if (auto unknown = unknown_option(*sub, args)) {
    std::fprintf(stderr, "fogscreen %s: error: %s\n%s\n", name.c_str(), unknown->c_str(), hint.c_str());
    return kExitUsage;
  }
  std::vector<std::string> reversed(args.rbegin(), args.rend());  // CLI11 takes them last first
  reversed.push_back(name);
  try {
    app.parse(reversed);
  } catch (const CLI::CallForHelp&) {
    std::printf("%s", sub->help("fogscreen").c_str());
    return kExitOk;
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "fogscreen %s: error: %s\n%s\n", name.c_str(), e.what(), hint.c_str());
    return kExitUsage;
  }
  fog::init_logging({.level = log_level});
  try {
    return run();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fogscreen %s: error: %s\n", name.c_str(), e.what());
    return kExitFailed;
  }
}

}  // namespace

int main(int argc, char** argv) {
  const std::vector<std::string> args(argv + 1, argv + argc);
  std::string log_level = "info";
  bool help = false;
  bool version = false;
  size_t at = 0;
  // Options before the command, then the command's name.
  for (; at < args.size() && !args[at].empty() && args[at][0] == '-'; ++at) {
    const std::string& a = args[at];
    if (a == "--help" || a == "-h") {
      help = true;
    } else if (a == "--version") {
      version = true;
    } else if (a == "--log-level" || a.rfind("--log-level=", 0) == 0) {
      if (a == "--log-level" && at + 1 == args.size()) return usage_error("--log-level needs a value");
      log_level = a == "--log-level" ? args[++at] : a.substr(a.find('=') + 1);
      if (std::find(kLogLevels.begin(), kLogLevels.end(), log_level) == kLogLevels.end()) {
        return usage_error("--log-level: '" + log_level + "' is not one of trace, debug, info, warn, error, off");
      }
    } else {
      const std::string name = a.substr(0, a.find('='));
      return usage_error("unknown option '" + name + "'" + suggestion(name, kGlobalOptions));
    }
  }
  if (version) {
    std::printf("fogscreen %s\n", FOG_VERSION);
    return kExitOk;
  }
  if (at == args.size()) {
    if (help) return print_overview();
    return usage_error("a sub-command is required",
                       "Commands: " + joined_command_names() + "\nRun 'fogscreen help' for what each does.");
  }
  std::string name = args[at++];
  bool help_only = help;
  if (name == "help") {
    if (at == args.size()) return print_overview();
    name = args[at++];
    help_only = true;
    if (at != args.size()) return usage_error("help takes one command, got '" + args[at] + "' too");
  }
  const fog::app::CommandPlace* place = fog::app::find_command(name);
  if (!place) return usage_error("unknown sub-command '" + name + "'" + suggestion(name, command_names()));
  return run_command(*place, log_level, std::vector<std::string>(args.begin() + at, args.end()), help_only);
}
