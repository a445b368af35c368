// Reading JSON configuration files (installation, scene, world, calibration) with diagnostics that
// name the file, the JSON path ("outputs[1].size_px") and what was expected, with a did-you-mean for
// near-miss keys. Every problem of a file is collected, so a user sees all of them at once.
#pragma once

#include <array>
#include <filesystem>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "fog/core/result.hpp"

namespace fog {

using Json = nlohmann::json;

// Collects the problems found in one file.
class Diagnostics {
 public:
  explicit Diagnostics(std::string file) : file_(std::move(file)) {}
  void error(const std::string& path, const std::string& message);
  bool ok() const { return messages_.empty(); }
  const std::vector<std::string>& messages() const { return messages_; }
  const std::string& file() const { return file_; }
  // All messages, one per line: "<file>: <path>: <message>".
  std::string to_string() const;
  Error to_error() const { return Error(to_string()); }

 private:
  std::string file_;
  std::vector<std::string> messages_;
};

// Deepest nesting of arrays/objects parse_json accepts. Configuration files need a handful of
// levels; the limit keeps every later walk of the tree (copies, dump(), messages) off the end of
// the stack whatever the file holds.
inline constexpr int kJsonMaxDepth = 256;

// Parses JSON text (comments allowed); a syntax error names the file, line and column, and so does
// nesting deeper than `max_depth` (checked before any tree is built, in one pass over the text).
Result<Json> parse_json(const std::string& text, const std::string& file_name, int max_depth = kJsonMaxDepth);
Result<Json> read_json_file(const std::filesystem::path& path);

// A view of one JSON object inside a file. Reading a key marks it known; finish() reports the
// unknown ones (typos) with a did-you-mean. Not thread-safe; cheap to copy.
class JsonObject {
 public:
  // `node` must outlive this object. A non-object node is reported once and reads as empty.
  JsonObject(const Json& node, std::string path, Diagnostics& diag);

  const std::string& path() const { return path_; }
  std::string child_path(const std::string& key) const;
  bool has(const std::string& key) const;
  const Json* raw(const std::string& key);  // marks the key known; nullptr when absent
  Diagnostics& diagnostics() { return *diag_; }

  // Required/optional scalars. `out` keeps its value (the default) when the key is absent or wrong.
  bool get(const std::string& key, bool& out, bool required = false);
  bool get(const std::string& key, std::string& out, bool required = false);
  bool get(const std::string& key, double& out, bool required = false,
           double min = -std::numeric_limits<double>::infinity(), double max = std::numeric_limits<double>::infinity());
  bool get(const std::string& key, float& out, bool required = false,
           double min = -std::numeric_limits<double>::infinity(), double max = std::numeric_limits<double>::infinity());
  bool get(const std::string& key, int& out, bool required = false, int min = std::numeric_limits<int>::min(),
           int max = std::numeric_limits<int>::max());
  // Fixed-size numeric arrays ([x, y, z], [w, h]); every element within [min, max].
  template <size_t N>
  bool get(const std::string& key, std::array<double, N>& out, bool required = false,
           double min = -std::numeric_limits<double>::infinity(),
           double max = std::numeric_limits<double>::infinity()) {
    std::vector<double> v;
    if (!get_numbers(key, N, v, required, min, max, false)) return false;
    for (size_t i = 0; i < N; ++i) out[i] = v[i];
    return true;
  }
  template <size_t N>
  bool get(const std::string& key, std::array<int, N>& out, bool required = false,
           int min = std::numeric_limits<int>::min(), int max = std::numeric_limits<int>::max()) {
    std::vector<double> v;
    if (!get_numbers(key, N, v, required, min, max, true)) return false;
    for (size_t i = 0; i < N; ++i) out[i] = static_cast<int>(v[i]);
    return true;
  }
  // A string that must be one of `choices`.
  bool get_enum(const std::string& key, std::string& out, const std::vector<std::string>& choices,
                bool required = false);

  // Child object / array of objects. An absent optional child reads as an empty object.
  std::optional<JsonObject> object(const std::string& key, bool required = false);
  std::vector<JsonObject> objects(const std::string& key, bool required = false);
  // Array of fixed-size number arrays, e.g. polylines [[x, y], ...]; `count` 0 = any length.
  bool get_points(const std::string& key, size_t dims, std::vector<std::vector<double>>& out, size_t count = 0,
                  bool required = false);

  // Marks keys as known without reading them (e.g. sections parsed by another module).
  void allow(const std::string& key);
  // Reports every key that was never read or allowed, with a did-you-mean.
  void finish();

  void error(const std::string& key, const std::string& message);

 private:
  bool get_numbers(const std::string& key, size_t n, std::vector<double>& out, bool required, double min, double max,
                   bool integers);
  const Json* fetch(const std::string& key, bool required);

  const Json* node_;
  std::string path_;
  Diagnostics* diag_;
  std::shared_ptr<std::vector<std::string>> known_;
};

// Short JSON rendering of a value for messages ("\"abc\"", "[1, 2]", "an object").
std::string describe_json(const Json& value);

}  // namespace fog
