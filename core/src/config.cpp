#include "fog/core/config.hpp"
#include "fog/core/config_version.hpp"

#include <cmath>
#include <sstream>

#include "fog/core/file.hpp"
#include "fog/core/strings.hpp"

namespace fog {

void Diagnostics::error(const std::string& path, const std::string& message) {
  messages_.push_back(path.empty() ? message : path + ": " + message);
}

std::string Diagnostics::to_string() const {
  std::string out;
  for (const auto& m : messages_) {
    if (!out.empty()) out += '\n';
    out += file_ + ": " + m;
  }
  return out;
}

namespace {

// "line:column" of a byte offset, which is what an editor shows.
std::string line_column(const std::string& text, size_t offset) {
  offset = std::min(offset, text.size());
  size_t line = 1, col = 1;
  for (size_t i = 0; i < offset; ++i) {
    if (text[i] == '\n') {
      ++line;
      col = 1;
    } else {
      ++col;
    }
  }
  return std::to_string(line) + ":" + std::to_string(col);
}

// Byte offset of the first '[' or '{' that opens a level deeper than `max_depth`, or npos. Skips
// strings and comments as nlohmann's lexer does ("//" to the end of the line, "/* */"); text the
// lexer rejects does not matter, the parser fails on it anyway.
size_t too_deep_at(const std::string& t, int max_depth) {
  int depth = 0;
  for (size_t i = 0; i < t.size(); ++i) {
    const char c = t[i];
    if (c == '"') {
      for (++i; i < t.size() && t[i] != '"'; ++i) {
        if (t[i] == '\\') ++i;
      }
    } else if (c == '/' && i + 1 < t.size() && t[i + 1] == '/') {
      i = t.find_first_of("\n\r", i);
      if (i == std::string::npos) return std::string::npos;
    } else if (c == '/' && i + 1 < t.size() && t[i + 1] == '*') {
      i = t.find("*/", i + 2);
      if (i == std::string::npos) return std::string::npos;
      ++i;
    } else if (c == '[' || c == '{') {
      if (++depth > max_depth) return i;
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    }
  }
  return std::string::npos;
}

}  // namespace

Result<Json> parse_json(const std::string& text, const std::string& file_name, int max_depth) {
  if (size_t at = too_deep_at(text, max_depth); at != std::string::npos) {
    return Error(file_name + ":" + line_column(text, at) + ": JSON nested deeper than " + std::to_string(max_depth) +
                 " levels (the limit for input files)");
  }
  try {
    return Json::parse(text, nullptr, /*allow_exceptions=*/true, /*ignore_comments=*/true);
  } catch (const Json::parse_error& e) {
    std::string what = e.what();
    auto pos = what.find("syntax error");
    if (pos != std::string::npos) what = what.substr(pos);
    return Error(file_name + ":" + line_column(text, e.byte > 0 ? e.byte - 1 : 0) + ": invalid JSON (" + what + ")");
  } catch (const Json::exception& e) {
    // Not a syntax error but a value the parser cannot hold (a number like 4e999 overflows).
    return Error(file_name + ": invalid JSON (" + std::string(e.what()) + ")");
  }
}

Result<Json> read_json_file(const std::filesystem::path& path) {
  auto text = read_file(path, kMaxConfigFileBytes);
  if (!text) return text.error();
  return parse_json(*text, path.string());
}

std::string describe_json(const Json& v) {
  switch (v.type()) {
    case Json::value_t::object:
      return "an object";
    case Json::value_t::array: {
      // Only flat arrays are printed: dump() recurses, and a nested one would not fit anyway.
      bool flat = v.size() <= 40;
      for (const auto& e : v) flat = flat && !e.is_structured();
      std::string s = flat ? v.dump() : std::string();
      return !flat || s.size() > 40 ? "an array of " + std::to_string(v.size()) + " elements" : s;
    }
    case Json::value_t::null:
      return "null";
    default: {
      std::string s = v.dump();
      return s.size() > 40 ? s.substr(0, 37) + "..." : s;
    }
  }
}

JsonObject::JsonObject(const Json& node, std::string path, Diagnostics& diag)
    : node_(&node), path_(std::move(path)), diag_(&diag), known_(std::make_shared<std::vector<std::string>>()) {
  if (!node.is_object()) {
    diag.error(path_.empty() ? "(top level)" : path_, "expected an object, got " + describe_json(node));
    static const Json kEmpty = Json::object();
    node_ = &kEmpty;
  }
}

std::string JsonObject::child_path(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }

bool JsonObject::has(const std::string& key) const { return node_->contains(key); }

void JsonObject::allow(const std::string& key) { known_->push_back(key); }

void JsonObject::error(const std::string& key, const std::string& message) {
  diag_->error(key.empty() ? path_ : child_path(key), message);
}

const Json* JsonObject::fetch(const std::string& key, bool required) {
  known_->push_back(key);
  auto it = node_->find(key);
  if (it == node_->end()) {
    if (required) error(key, "required field is missing");
    return nullptr;
  }
  return &*it;
}

const Json* JsonObject::raw(const std::string& key) { return fetch(key, false); }

bool JsonObject::get(const std::string& key, bool& out, bool required) {
  const Json* v = fetch(key, required);
  if (!v) return false;
  if (!v->is_boolean()) {
    error(key, "expected true or false, got " + describe_json(*v));
    return false;
  }
  out = v->get<bool>();
  return true;
}

bool JsonObject::get(const std::string& key, std::string& out, bool required) {
  const Json* v = fetch(key, required);
  if (!v) return false;
  if (!v->is_string()) {
    error(key, "expected a string, got " + describe_json(*v));
    return false;
  }
  out = v->get<std::string>();
  return true;
}

static std::string range_text(double min, double max) {
  std::ostringstream s;
  if (std::isfinite(min) && std::isfinite(max)) {
    s << "between " << min << " and " << max;
  } else if (std::isfinite(min)) {
    s << ">= " << min;
  } else if (std::isfinite(max)) {
    s << "<= " << max;
  }
  return s.str();
}

bool JsonObject::get(const std::string& key, double& out, bool required, double min, double max) {
  const Json* v = fetch(key, required);
  if (!v) return false;
  if (!v->is_number()) {
    error(key, "expected a number, got " + describe_json(*v));
    return false;
  }
  double d = v->get<double>();
  if (!(d >= min && d <= max)) {
    error(key, "expected a number " + range_text(min, max) + ", got " + describe_json(*v));
    return false;
  }
  out = d;
  return true;
}

bool JsonObject::get(const std::string& key, float& out, bool required, double min, double max) {
  double d = out;
  if (!get(key, d, required, min, max)) return false;
  out = static_cast<float>(d);
  return true;
}

bool JsonObject::get(const std::string& key, int& out, bool required, int min, int max) {
  const Json* v = fetch(key, required);
  if (!v) return false;
  if (!v->is_number_integer()) {
    error(key, "expected an integer, got " + describe_json(*v));
    return false;
  }
  auto i = v->get<int64_t>();
  if (i < min || i > max) {
    error(key, "expected an integer " + range_text(min, max) + ", got " + describe_json(*v));
    return false;
  }
  out = static_cast<int>(i);
  return true;
}

bool get_version(JsonObject& obj, const std::string& key, int& out, int newest, bool required, int oldest) {
  if (!obj.has(key)) {
    if (required) obj.error(key, "required field is missing");
    obj.allow(key);
    return false;
  }
  const Json& v = *obj.raw(key);
  if (!v.is_number_integer() || v.get<int64_t>() < oldest || v.get<int64_t>() > newest) {
    obj.error(key, unknown_version_message(describe_json(v), oldest, newest));
    return false;
  }
  out = static_cast<int>(v.get<int64_t>());
  return true;
}

std::string unknown_version_message(const std::string& version, int oldest, int newest) {
  const std::string known =
      oldest == newest ? std::to_string(newest) : std::to_string(oldest) + " to " + std::to_string(newest);
  return version + " is not a version this build knows (it reads " + known + ")";
}

bool JsonObject::get_numbers(const std::string& key, size_t n, std::vector<double>& out, bool required, double min,
                             double max, bool integers) {
  const Json* v = fetch(key, required);
  if (!v) return false;
  std::string what = std::string("an array of ") + std::to_string(n) + (integers ? " integers" : " numbers");
  std::string range = range_text(min, max);
  if (!range.empty()) what += " " + range;
  if (!v->is_array() || v->size() != n) {
    error(key, "expected " + what + ", got " + describe_json(*v));
    return false;
  }
  out.clear();
  for (size_t i = 0; i < n; ++i) {
    const Json& e = (*v)[i];
    bool type_ok = integers ? e.is_number_integer() : e.is_number();
    if (!type_ok || !(e.get<double>() >= min && e.get<double>() <= max)) {
      diag_->error(child_path(key) + "[" + std::to_string(i) + "]", "expected " + what + ", got " + describe_json(e));
      return false;
    }
    out.push_back(e.get<double>());
  }
  return true;
}

bool JsonObject::get_enum(const std::string& key, std::string& out, const std::vector<std::string>& choices,
                          bool required) {
  std::string s;
  if (!get(key, s, required)) return false;
  for (const auto& c : choices) {
    if (c == s) {
      out = s;
      return true;
    }
  }
  std::string list;
  for (const auto& c : choices) list += (list.empty() ? "\"" : ", \"") + c + "\"";
  std::string msg = "expected one of " + list + ", got \"" + s + "\"";
  if (auto guess = did_you_mean(s, choices)) msg += " (did you mean \"" + *guess + "\"?)";
  error(key, msg);
  return false;
}

std::optional<JsonObject> JsonObject::object(const std::string& key, bool required) {
  const Json* v = fetch(key, required);
  if (!v) return std::nullopt;
  return JsonObject(*v, child_path(key), *diag_);
}

std::vector<JsonObject> JsonObject::objects(const std::string& key, bool required) {
  std::vector<JsonObject> out;
  const Json* v = fetch(key, required);
  if (!v) return out;
  if (!v->is_array()) {
    error(key, "expected an array of objects, got " + describe_json(*v));
    return out;
  }
  for (size_t i = 0; i < v->size(); ++i) {
    out.emplace_back((*v)[i], child_path(key) + "[" + std::to_string(i) + "]", *diag_);
  }
  return out;
}

bool JsonObject::get_points(const std::string& key, size_t dims, std::vector<std::vector<double>>& out, size_t count,
                            bool required) {
  const Json* v = fetch(key, required);
  if (!v) return false;
  std::string what = "an array of [" + std::string(dims == 2 ? "x, y" : dims == 3 ? "x, y, z" : "...") + "]";
  if (!v->is_array() || (count && v->size() != count)) {
    error(key, "expected " + (count ? std::to_string(count) + " points, " : std::string()) + what + ", got " +
                   describe_json(*v));
    return false;
  }
  std::vector<std::vector<double>> pts;
  for (size_t i = 0; i < v->size(); ++i) {
    const Json& p = (*v)[i];
    bool good = p.is_array() && p.size() == dims;
    for (size_t d = 0; good && d < dims; ++d) {
      good = p[d].is_number() && std::isfinite(p[d].get<double>());
    }
    if (!good) {
      diag_->error(child_path(key) + "[" + std::to_string(i) + "]",
                   "expected a point of " + std::to_string(dims) + " numbers, got " + describe_json(p));
      return false;
    }
    std::vector<double> q(dims);
    for (size_t d = 0; d < dims; ++d) q[d] = p[d].get<double>();
    pts.push_back(std::move(q));
  }
  out = std::move(pts);
  return true;
}

void JsonObject::finish() {
  for (auto it = node_->begin(); it != node_->end(); ++it) {
    const std::string& key = it.key();
    bool known = false;
    for (const auto& k : *known_) known = known || k == key;
    if (known) continue;
    std::string msg = "unknown field";
    if (auto guess = did_you_mean(key, *known_)) msg += " (did you mean \"" + *guess + "\"?)";
    diag_->error(child_path(key), msg);
  }
}

}  // namespace fog
