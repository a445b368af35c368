// The registry and the option checks of command.hpp. Compiled into the executable and into each
// command module, so every image has its own registry.
#include "command.hpp"

#include <unistd.h>

#include <charconv>
#include <cmath>
#include <filesystem>

#include "fog/core/strings.hpp"

namespace fs = std::filesystem;

namespace fog::app {

std::vector<CommandInfo>& command_registry() {
  static std::vector<CommandInfo> registry;
  return registry;
}

namespace {

// Empty when `text` is a finite number in [lo, hi], else why not.
std::string check_number(const std::string& text, double lo, double hi) {
  double value = 0;
  const char* end = text.data() + text.size();
  auto [p, ec] = std::from_chars(text.data(), end, value);
  if (text.empty() || ec != std::errc() || p != end) {
    if (ec == std::errc::result_out_of_range) return "\"" + text + "\" is out of range";
    return "\"" + text + "\" is not a number";
  }
  if (!std::isfinite(value)) return "\"" + text + "\" is not a finite number";
  if (value < lo || value > hi) {
    return "\"" + text + "\" is outside " + CLI::detail::to_string(lo) + ".." + CLI::detail::to_string(hi);
  }
  return {};
}

std::string describe_folder(const fs::path& p) { return p.empty() ? std::string(".") : p.string(); }

}  // namespace

const CLI::Validator& finite() {
  static const CLI::Validator v([](std::string& s) { return check_number(s, -HUGE_VAL, HUGE_VAL); }, "FINITE",
                                "finite");
  return v;
}

CLI::Validator finite_range(double lo, double hi) {
  return CLI::Validator([lo, hi](std::string& s) { return check_number(s, lo, hi); },
                        "FINITE in [" + CLI::detail::to_string(lo) + " - " + CLI::detail::to_string(hi) + "]",
                        "finite_range");
}

const CLI::Validator& port() {
  static const CLI::Validator v(
      [](std::string& s) {
        int value = 0;
        const char* end = s.data() + s.size();
        auto [p, ec] = std::from_chars(s.data(), end, value);
        if (s.empty() || ec != std::errc() || p != end || value < 1 || value > 65535) {
          return "\"" + s + "\" is not a port (1..65535)";
        }
        return std::string();
      },
      "PORT 1..65535", "port");
  return v;
}

const CLI::Validator& host_port() {
  static const CLI::Validator v(
      [](std::string& s) {
        auto parsed = parse_host_port(s);
        return parsed ? std::string() : parsed.error().message;
      },
      "HOST:PORT", "host_port");
  return v;
}

const CLI::Validator& writable_file() {
  static const CLI::Validator v(
      [](std::string& s) {
        if (s.empty()) return std::string("empty file name");
        const fs::path file(s);
        std::error_code ec;
        if (fs::is_directory(file, ec)) return s + " is a folder, not a file";
        const fs::path folder = file.parent_path();
        const std::string name = describe_folder(folder);
        if (!fs::is_directory(folder.empty() ? fs::path(".") : folder, ec)) {
          return "cannot write " + s + ": the folder " + name + " does not exist";
        }
        if (access(folder.empty() ? "." : folder.c_str(), W_OK | X_OK) != 0) {
          return "cannot write " + s + ": the folder " + name + " is not writable";
        }
        return std::string();
      },
      "FILE (writable)", "writable_file");
  return v;
}

const CLI::Validator& writable_dir() {
  static const CLI::Validator v(
      [](std::string& s) {
        if (s.empty()) return std::string("empty folder name");
        fs::path at = fs::absolute(fs::path(s)).lexically_normal();
        std::error_code ec;
        // The nearest part of the path that exists decides: a folder to write in or to create in.
        while (!fs::exists(at, ec) && at.has_parent_path() && at.parent_path() != at) at = at.parent_path();
        if (!fs::is_directory(at, ec)) return "cannot write into " + s + ": " + at.string() + " is not a folder";
        if (access(at.c_str(), W_OK | X_OK) != 0) {
          return "cannot write into " + s + ": the folder " + at.string() + " is not writable";
        }
        return std::string();
      },
      "DIR (writable)", "writable_dir");
  return v;
}

}  // namespace fog::app
