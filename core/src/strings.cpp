#include "fog/core/strings.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>

namespace fog {

size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      size_t sub = prev[j - 1] + (std::tolower(static_cast<unsigned char>(a[i - 1])) ==
                                          std::tolower(static_cast<unsigned char>(b[j - 1]))
                                      ? 0
                                      : 1);
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, sub});
    }
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

std::optional<std::string> did_you_mean(std::string_view word, const std::vector<std::string>& candidates) {
  std::optional<std::string> best;
  size_t best_d = SIZE_MAX;
  for (const auto& c : candidates) {
    size_t d = edit_distance(word, c);
    if (d < best_d) {
      best_d = d;
      best = c;
    }
  }
  // Plausible typo: a few edits, relative to the word's length.
  size_t limit = std::max<size_t>(1, std::min<size_t>(3, word.size() / 3 + 1));
  if (best && best_d > 0 && best_d <= limit) return best;
  return std::nullopt;
}

std::vector<std::string_view> split_whitespace(std::string_view line) {
  std::vector<std::string_view> out;
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && std::isspace(static_cast<unsigned char>(line[i]))) ++i;
    size_t start = i;
    while (i < line.size() && !std::isspace(static_cast<unsigned char>(line[i]))) ++i;
    if (i > start) out.push_back(line.substr(start, i - start));
  }
  return out;
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return s;
}

bool starts_with(std::string_view s, std::string_view prefix) { return s.substr(0, prefix.size()) == prefix; }

std::string to_lower(std::string_view s) {
  std::string out(s);
  for (auto& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

std::optional<std::vector<double>> parse_number_list(std::string_view text, char sep) {
  std::vector<double> out;
  size_t start = 0;
  while (start <= text.size()) {
    size_t end = text.find(sep, start);
    if (end == std::string_view::npos) end = text.size();
    auto tok = trim(text.substr(start, end - start));
    if (tok.empty()) return std::nullopt;
    double v = 0;
    auto [p, ec] = std::from_chars(tok.data(), tok.data() + tok.size(), v);
    if (ec != std::errc() || p != tok.data() + tok.size()) return std::nullopt;
    out.push_back(v);
    start = end + 1;
  }
  return out;
}

Result<HostPort> parse_host_port(std::string_view text) {
  const std::string quoted = "\"" + std::string(text) + "\"";
  auto fail = [&](const std::string& why) -> Result<HostPort> {
    return Error("expected HOST:PORT (an IPv6 address in brackets: [::1]:3333), got " + quoted + ": " + why);
  };
  HostPort out;
  std::string_view port;
  if (!text.empty() && text.front() == '[') {
    const size_t close = text.find(']');
    if (close == std::string_view::npos) return fail("no ']' after the IPv6 address");
    out.host = std::string(text.substr(1, close - 1));
    if (out.host.empty() || out.host.find(':') == std::string::npos) return fail("not an IPv6 address in brackets");
    if (close + 1 >= text.size() || text[close + 1] != ':') return fail("no ':PORT' after ']'");
    port = text.substr(close + 2);
  } else {
    const size_t colon = text.rfind(':');
    if (colon == std::string_view::npos) return fail("no ':PORT'");
    if (text.find(':') != colon) return fail("an IPv6 address needs brackets");
    out.host = std::string(text.substr(0, colon));
    if (out.host.empty()) return fail("empty host");
    port = text.substr(colon + 1);
  }
  int value = 0;
  auto [p, ec] = std::from_chars(port.data(), port.data() + port.size(), value);
  if (port.empty() || ec != std::errc() || p != port.data() + port.size()) {
    if (ec == std::errc::result_out_of_range) return fail("the port must be 1..65535");
    return fail("the port is not a number");
  }
  if (value < 1 || value > 65535) return fail("the port must be 1..65535");
  out.port = value;
  return out;
}

}  // namespace fog
