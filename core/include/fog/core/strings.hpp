// Small string helpers used by diagnostics and parsers.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "fog/core/result.hpp"

namespace fog {

size_t edit_distance(std::string_view a, std::string_view b);
// The candidate closest to `word` when it is a plausible typo of it, else nullopt.
std::optional<std::string> did_you_mean(std::string_view word, const std::vector<std::string>& candidates);
std::vector<std::string_view> split_whitespace(std::string_view line);
std::string_view trim(std::string_view s);
bool starts_with(std::string_view s, std::string_view prefix);
std::string to_lower(std::string_view s);
// Parses "x,y,z" style lists of numbers; nullopt on any malformed element.
std::optional<std::vector<double>> parse_number_list(std::string_view text, char sep = ',');

struct HostPort {
  std::string host;  // a name, an IPv4 address, or an IPv6 address without its brackets
  int port = 0;      // 1..65535
};
// Parses "HOST:PORT" as options take it: "localhost:3333", "10.0.0.2:3333", "[::1]:3333",
// "[fe80::1%eth0]:3333". An IPv6 address needs its brackets (otherwise its colons are ambiguous);
// the port is a decimal 1..65535. Errors say what was expected and quote the text.
Result<HostPort> parse_host_port(std::string_view text);

}  // namespace fog
