// Small string helpers used by diagnostics and parsers.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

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

}  // namespace fog
