#include "fog/core/file.hpp"

#include <gtest/gtest.h>
#include <zlib.h>

#include "fog/test/support.hpp"

namespace fog {
namespace {

TEST(File, AtomicWriteAndGzipRead) {
  test::TempDir dir;
  ASSERT_TRUE(write_file_atomic(dir / "a.txt", "hello").ok());
  EXPECT_EQ(read_file(dir / "a.txt").value(), "hello");
  EXPECT_FALSE(std::filesystem::exists(dir / "a.txt.tmp"));

  gzFile gz = gzopen((dir / "b.gz").c_str(), "wb");
  gzputs(gz, "compressed text\n");
  gzclose(gz);
  EXPECT_EQ(read_file_maybe_gzip(dir / "b.gz").value(), "compressed text\n");
  EXPECT_EQ(read_file_maybe_gzip(dir / "a.txt").value(), "hello");
}

TEST(File, TruncatedGzipIsAnError) {
  test::TempDir dir;
  gzFile gz = gzopen((dir / "c.gz").c_str(), "wb");
  for (int i = 0; i < 1000; ++i) gzputs(gz, "some longer text to compress 0123456789\n");
  gzclose(gz);
  auto data = read_file(dir / "c.gz").value();
  test::write_text(dir / "t.gz", data.substr(0, data.size() / 2));
  auto r = read_file_maybe_gzip(dir / "t.gz");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("t.gz"), std::string::npos);
}

TEST(File, MissingFileNamesPath) {
  auto r = read_file("/nonexistent/x.json");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("/nonexistent/x.json"), std::string::npos);
}

}  // namespace
}  // namespace fog
