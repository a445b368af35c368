#include "fog/test/support.hpp"

#include <atomic>
#include <fstream>
#include <unistd.h>

namespace fog::test {

std::filesystem::path data_dir() { return FOG_TEST_DATA_DIR; }
std::filesystem::path shared_data_dir() {
  if (const char* env = std::getenv("FOG_SHARED_DATA_DIR")) return env;
  return FOG_SHARED_DATA_DIR;
}
std::filesystem::path source_dir() { return FOG_SOURCE_DIR; }
std::filesystem::path binary_dir() { return FOG_BINARY_DIR; }

TempDir::TempDir() {
  static std::atomic<int> counter{0};
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string name = info ? std::string(info->test_suite_name()) + "." + info->name() : "test";
  for (auto& c : name) {
    if (c == '/') c = '_';
  }
  path_ = binary_dir() / "test-tmp" / (name + "-" + std::to_string(getpid()) + "-" + std::to_string(counter++));
  std::filesystem::remove_all(path_);
  std::filesystem::create_directories(path_);
}

TempDir::~TempDir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  bool failed = info && info->result() && info->result()->Failed();
  if (!failed) {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
}

void write_text(const std::filesystem::path& path, const std::string& text) {
  std::filesystem::create_directories(path.parent_path());
  std::ofstream out(path, std::ios::binary);
  out << text;
}

}  // namespace fog::test
