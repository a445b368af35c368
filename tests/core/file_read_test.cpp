// The one gate every input file passes: regular files only, no blocking, a size cap, clear errors.
#include <sys/stat.h>

#include <gtest/gtest.h>

#include "fog/core/file.hpp"
#include "fog/test/support.hpp"

namespace fog {
namespace {

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

TEST(FileRead, ReadsAndMapsWholeFile) {
  test::TempDir dir;
  std::string text(100000, 'x');
  text[99999] = 'y';
  test::write_text(dir / "a.bin", text);
  EXPECT_EQ(read_file(dir / "a.bin").value(), text);
  auto m = MappedFile::open(dir / "a.bin");
  ASSERT_TRUE(m.ok()) << m.error().message;
  EXPECT_EQ(m->view(), text);
  MappedFile moved = std::move(*m);
  EXPECT_EQ(moved.view(), text);

  test::write_text(dir / "empty", "");
  EXPECT_EQ(read_file(dir / "empty").value(), "");
  auto e = MappedFile::open(dir / "empty");
  ASSERT_TRUE(e.ok());
  EXPECT_TRUE(e->view().empty());
}

TEST(FileRead, DirectoryIsNamedAsOne) {
  test::TempDir dir;
  auto r = read_file(dir.path());
  ASSERT_FALSE(r.ok());
  EXPECT_TRUE(contains(r.error().message, "is a directory")) << r.error().message;
  auto m = MappedFile::open(dir.path());
  ASSERT_FALSE(m.ok());
  EXPECT_TRUE(contains(m.error().message, "is a directory")) << m.error().message;
}

TEST(FileRead, FifoIsRefusedWithoutBlocking) {
  test::TempDir dir;
  const auto fifo = dir / "pipe.ply";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  auto r = read_file(fifo);  // would block forever in open() or read() without the checks
  ASSERT_FALSE(r.ok());
  EXPECT_TRUE(contains(r.error().message, "FIFO")) << r.error().message;
  EXPECT_TRUE(contains(r.error().message, "pipe.ply")) << r.error().message;
  EXPECT_FALSE(MappedFile::open(fifo).ok());
}

TEST(FileRead, DevZeroAndLinksToItAreRefusedAtOnce) {
  test::TempDir dir;
  std::filesystem::create_symlink("/dev/zero", dir / "model.ply");
  for (const auto& p : {std::filesystem::path("/dev/zero"), dir / "model.ply"}) {
    auto r = read_file(p);
    ASSERT_FALSE(r.ok());
    EXPECT_TRUE(contains(r.error().message, "character device")) << r.error().message;
    EXPECT_TRUE(contains(r.error().message, p.string())) << r.error().message;
    EXPECT_FALSE(MappedFile::open(p).ok());
  }
}

TEST(FileRead, SizeCapNamesFileAndLimit) {
  test::TempDir dir;
  test::write_text(dir / "big.json", std::string(1000, ' '));
  auto r = read_file(dir / "big.json", 999);
  ASSERT_FALSE(r.ok());
  EXPECT_TRUE(contains(r.error().message, "big.json")) << r.error().message;
  EXPECT_TRUE(contains(r.error().message, "1000 bytes")) << r.error().message;
  EXPECT_TRUE(contains(r.error().message, "limit of 999 bytes")) << r.error().message;
  EXPECT_FALSE(MappedFile::open(dir / "big.json", 999).ok());
  EXPECT_TRUE(read_file(dir / "big.json", 1000).ok());
  EXPECT_GE(default_max_file_bytes(), uint64_t{1} << 28);
  EXPECT_LE(default_max_file_bytes(), kMaxModelFileBytes);
}

TEST(FileRead, ProcStyleZeroSizeFileIsReadToTheEnd) {
  auto r = read_file("/proc/self/status");
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_TRUE(contains(*r, "Name:"));
  EXPECT_FALSE(read_file("/proc/self/status", 10).ok());
}

}  // namespace
}  // namespace fog
