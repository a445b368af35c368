// Hostile inputs for the core readers (issue #20): JSON nested to blow the stack, gzip bombs, and
// host:port options. Every input is generated here; each case checks that nothing crashes, that
// the message names the file and the limit, and (where it can be measured in-process) that peak
// memory stays within a generous budget.
#include <sys/resource.h>
#include <zlib.h>

#include <cstdlib>
#include <string>

#include <gtest/gtest.h>

#include "fog/core/config.hpp"
#include "fog/core/file.hpp"
#include "fog/core/strings.hpp"
#include "fog/test/support.hpp"

namespace fog {
namespace {

size_t peak_rss_bytes() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<size_t>(u.ru_maxrss) * 1024;  // Linux: kilobytes
}

std::string nested_arrays(size_t depth) { return std::string(depth, '[') + std::string(depth, ']'); }

TEST(HostileJson, TwoHundredThousandLevelsFailWithTheLimitAndPosition) {
  const std::string text = "{\"a\": " + nested_arrays(200000) + "}";  // about 400 KB
  auto r = parse_json(text, "deep.json");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("deep.json:1:"), std::string::npos) << r.error().message;
  EXPECT_NE(r.error().message.find("nested deeper than 256 levels"), std::string::npos) << r.error().message;
}

TEST(HostileJson, TheLimitIsExact) {
  // The top-level object counts as one level.
  EXPECT_TRUE(parse_json("{\"a\": " + nested_arrays(kJsonMaxDepth - 1) + "}", "ok.json").ok());
  auto r = parse_json("{\"a\": " + nested_arrays(kJsonMaxDepth) + "}", "over.json");
  ASSERT_FALSE(r.ok());
  // Column of the 257th bracket: after `{"a": ` (6 chars) and 255 brackets.
  EXPECT_NE(r.error().message.find("over.json:1:262:"), std::string::npos) << r.error().message;
  EXPECT_TRUE(parse_json(nested_arrays(10), "small.json", 10).ok());
  EXPECT_FALSE(parse_json(nested_arrays(11), "small.json", 10).ok());
}

TEST(HostileJson, BracketsInStringsAndCommentsDoNotCount) {
  const std::string deep_text(1000, '[');
  const std::string text =
      "// " + deep_text + "\n{\"s\": \"" + deep_text + "\\\"" + deep_text + "\", /* " + deep_text + " */ \"t\": [[1]]}";
  auto r = parse_json(text, "strings.json");
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ((*r)["s"].get<std::string>().size(), 2001u);
}

TEST(HostileJson, DescribingADeepValueDoesNotRecurse) {
  auto r = parse_json(nested_arrays(200), "d.json");
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(describe_json(*r), "an array of 1 elements");
}

// A gzip stream of `bytes` zeros, made with zlib: about 1000:1.
std::string gzip_of_zeros(size_t bytes) {
  z_stream zs{};
  EXPECT_EQ(deflateInit2(&zs, 9, Z_DEFLATED, 15 + 16, 9, Z_DEFAULT_STRATEGY), Z_OK);
  std::string in(1 << 20, '\0'), out;
  char buf[1 << 16];
  size_t left = bytes;
  int rc = Z_OK;
  do {
    const size_t n = std::min(left, in.size());
    left -= n;
    zs.next_in = reinterpret_cast<Bytef*>(in.data());
    zs.avail_in = static_cast<uInt>(n);
    const int flush = left == 0 ? Z_FINISH : Z_NO_FLUSH;
    do {
      zs.next_out = reinterpret_cast<Bytef*>(buf);
      zs.avail_out = sizeof(buf);
      rc = deflate(&zs, flush);
      out.append(buf, sizeof(buf) - zs.avail_out);
    } while (zs.avail_out == 0);
  } while (left > 0 || rc != Z_STREAM_END);
  deflateEnd(&zs);
  return out;
}

TEST(HostileGzip, ABombStopsAtTheLimitWithFileAndLimitNamed) {
  test::TempDir dir;
  const size_t limit = size_t(8) << 20;
  const std::string bomb = gzip_of_zeros(size_t(64) << 20);  // 64 MiB of zeros in about 64 KB
  ASSERT_LT(bomb.size(), size_t(256) << 10);
  test::write_text(dir / "bomb.log.gz", bomb);
  const size_t rss_before = peak_rss_bytes();
  auto r = read_file_maybe_gzip(dir / "bomb.log.gz", limit);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("bomb.log.gz"), std::string::npos) << r.error().message;
  EXPECT_NE(r.error().message.find("limit of 8 MiB"), std::string::npos) << r.error().message;
  EXPECT_NE(r.error().message.find("FOG_GZIP_MAX_MB"), std::string::npos) << r.error().message;
  // Budget: the limit, the compressed file and slack; the whole expansion would be 64 MiB.
  EXPECT_LT(peak_rss_bytes() - rss_before, limit + bomb.size() + (size_t(32) << 20));
}

TEST(HostileGzip, OutputExactlyAtTheLimitIsRead) {
  const std::string data = gzip_of_zeros(size_t(1) << 20);
  auto r = gunzip(data, "exact.gz", size_t(1) << 20);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->size(), size_t(1) << 20);
  EXPECT_FALSE(gunzip(data, "exact.gz", (size_t(1) << 20) - 1).ok());
}

TEST(HostileGzip, TheDefaultLimitIsOverriddenByTheEnvironment) {
  ASSERT_EQ(unsetenv("FOG_GZIP_MAX_MB"), 0);
  EXPECT_EQ(gzip_max_output_bytes(), kGzipMaxOutputBytes);
  ASSERT_EQ(setenv("FOG_GZIP_MAX_MB", "1", 1), 0);
  EXPECT_EQ(gzip_max_output_bytes(), size_t(1) << 20);
  auto r = gunzip(gzip_of_zeros(size_t(2) << 20), "env.gz");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("limit of 1 MiB"), std::string::npos) << r.error().message;
  for (const char* bad : {"0", "-5", "12abc", ""}) {
    ASSERT_EQ(setenv("FOG_GZIP_MAX_MB", bad, 1), 0);
    EXPECT_EQ(gzip_max_output_bytes(), kGzipMaxOutputBytes) << bad;
  }
  ASSERT_EQ(unsetenv("FOG_GZIP_MAX_MB"), 0);
}

TEST(HostileGzip, GarbageAfterTheMagicIsACorruptStream) {
  std::string data = gzip_of_zeros(4096);
  for (size_t i = 10; i < data.size(); ++i) data[i] = static_cast<char>(i * 37);
  auto r = gunzip(data, "garbage.gz");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("garbage.gz: corrupt gzip data at compressed byte"), std::string::npos)
      << r.error().message;
}

TEST(HostPort, AcceptsNamesIpv4AndBracketedIpv6) {
  auto a = parse_host_port("localhost:3333");
  ASSERT_TRUE(a.ok());
  EXPECT_EQ(a->host, "localhost");
  EXPECT_EQ(a->port, 3333);
  auto b = parse_host_port("[::1]:3333");
  ASSERT_TRUE(b.ok()) << b.error().message;
  EXPECT_EQ(b->host, "::1");
  EXPECT_EQ(b->port, 3333);
  auto c = parse_host_port("[fe80::1%eth0]:65535");
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(c->host, "fe80::1%eth0");
  EXPECT_EQ(c->port, 65535);
  EXPECT_EQ(parse_host_port("10.0.0.2:1")->port, 1);
}

TEST(HostPort, RefusesWithTheReason) {
  auto why = [](const char* text) {
    auto r = parse_host_port(text);
    EXPECT_FALSE(r.ok()) << text;
    return r.ok() ? std::string() : r.error().message;
  };
  EXPECT_NE(why("localhost").find("no ':PORT'"), std::string::npos);
  EXPECT_NE(why("::1:3333").find("needs brackets"), std::string::npos);
  EXPECT_NE(why("[::1]3333").find("no ':PORT' after ']'"), std::string::npos);
  EXPECT_NE(why("[::1:3333").find("no ']'"), std::string::npos);
  EXPECT_NE(why("host:0").find("1..65535"), std::string::npos);
  EXPECT_NE(why("host:65536").find("1..65535"), std::string::npos);
  EXPECT_NE(why("host:99999999999999999999").find("1..65535"), std::string::npos);
  EXPECT_NE(why("host:-1").find("1..65535"), std::string::npos);
  EXPECT_NE(why("host:+1").find("not a number"), std::string::npos);
  EXPECT_NE(why("host:33x").find("not a number"), std::string::npos);
  EXPECT_NE(why(":3333").find("empty host"), std::string::npos);
  EXPECT_NE(why("[]:3333").find("not an IPv6 address"), std::string::npos);
  EXPECT_NE(why("host:0").find("\"host:0\""), std::string::npos);  // the text is quoted
}

}  // namespace
}  // namespace fog
