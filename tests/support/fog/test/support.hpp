// Helpers for the test suites: where test data lives, temp folders, and skipping politely when the
// real recorded data (../shared/data) is not present (an outside clone).
#pragma once

#include <filesystem>
#include <string>

#include <gtest/gtest.h>

namespace fog::test {

// tests/data inside the repository (the project's own fixtures).
std::filesystem::path data_dir();
// ../shared/data beside the repository (real recordings); may not exist.
std::filesystem::path shared_data_dir();
std::filesystem::path source_dir();
std::filesystem::path binary_dir();
// A fresh, empty folder under the build tree for this test; removed when the test passes.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};
void write_text(const std::filesystem::path& path, const std::string& text);

}  // namespace fog::test

// Skips the current test with a clear message when a shared data file is absent.
#define FOG_REQUIRE_SHARED_DATA(relative)                                                    \
  do {                                                                                       \
    if (!std::filesystem::exists(::fog::test::shared_data_dir() / (relative))) {             \
      GTEST_SKIP() << "real data " << (::fog::test::shared_data_dir() / (relative)).string() \
                   << " is absent (outside clone without ../shared/data); skipping";         \
    }                                                                                        \
  } while (0)
