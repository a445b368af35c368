// The example exhibits run off-screen with their scripted visits; their images are checked.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <string>

#include "fog/test/support.hpp"
#include "fog/viewer/image.hpp"
#include "runtime_fakes.hpp"

namespace fog {
namespace {

std::string run(const std::string& command) {
  std::string out;
  FILE* p = ::popen((command + " 2>&1").c_str(), "r");
  if (!p) return out;
  char buf[4096];
  while (size_t n = std::fread(buf, 1, sizeof(buf), p)) out.append(buf, n);
  const int rc = ::pclose(p);
  if (rc != 0) out += "\n[exit status " + std::to_string(rc) + "]";
  return out;
}

size_t captions(const std::filesystem::path& dir, const std::string& frame, const std::string& output) {
  auto im = viewer::read_png(dir / ("frame_" + frame + "s_" + output + ".png"));
  EXPECT_TRUE(im.ok()) << (im.ok() ? "" : im.error().message);
  return im.ok() ? runtime::test::caption_pixels(*im) : 0;
}

TEST(Examples, HotspotsShowTheCaptionOnTheTouchingSideOnly) {
  fog::test::TempDir dir;
  const std::string log = run(std::string(FOG_EXAMPLE_HOTSPOTS) + " --offscreen " + dir.path().string());
  ASSERT_EQ(log.find("exit status"), std::string::npos) << log;
  EXPECT_NE(log.find("hotspot \"the crown\" from the front"), std::string::npos) << log;
  EXPECT_NE(log.find("hotspot \"the plinth\" from the back"), std::string::npos) << log;
  // 5.5 s: the front visitor touched the crown; 9.5 s: the visitor, now behind, touched the plinth.
  EXPECT_GT(captions(dir.path(), "005.5", "front-projector"), 30u);
  EXPECT_EQ(captions(dir.path(), "005.5", "back-projector"), 0u);
  EXPECT_EQ(captions(dir.path(), "009.5", "front-projector"), 0u);
  EXPECT_GT(captions(dir.path(), "009.5", "back-projector"), 30u);
}

TEST(Examples, AttractLoopCyclesUntilAVisitorArrives) {
  fog::test::TempDir dir;
  const std::string log = run(std::string(FOG_EXAMPLE_ATTRACT_LOOP) + " --offscreen " + dir.path().string());
  ASSERT_EQ(log.find("exit status"), std::string::npos) << log;
  EXPECT_NE(log.find("scene: loading"), std::string::npos) << "it cycled scenes while nobody was there\n" << log;
  EXPECT_NE(log.find("visitor arrived on the front: attract loop paused"), std::string::npos) << log;
  // The invitation on both sides while nobody is there; after the visitor came, the welcome on
  // the front only.
  EXPECT_GT(captions(dir.path(), "002.0", "front-projector"), 30u);
  EXPECT_GT(captions(dir.path(), "002.0", "back-projector"), 30u);
  EXPECT_GT(captions(dir.path(), "012.0", "front-projector"), 30u);
  EXPECT_EQ(captions(dir.path(), "012.0", "back-projector"), 0u);
}

}  // namespace
}  // namespace fog
