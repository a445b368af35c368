// The HUD: the built-in font draws legible, distinct glyphs where asked, the panel fits its lines,
// and the text names what the operator needs (fps, ages, devices, eyes, side).
#include <gtest/gtest.h>

#include "fog/viewer/hud.hpp"

namespace fog::viewer {
namespace {

Image blank(int w, int h) {
  Image im{w, h, {}};
  im.rgba.assign(size_t(w) * h * 4, 0);
  for (size_t i = 3; i < im.rgba.size(); i += 4) im.rgba[i] = 255;
  return im;
}

int lit(const Image& im, int x0, int y0, int w, int h) {
  int n = 0;
  for (int y = y0; y < y0 + h; ++y) {
    for (int x = x0; x < x0 + w; ++x) n += im.pixel(x, y)[0] > 128;
  }
  return n;
}

TEST(Hud, DrawsGlyphsInsideTheirCellsOnly) {
  Image im = blank(64, 16);
  draw_text(im, 2, 3, "H1", {255, 255, 255, 255});
  EXPECT_EQ(text_size_px("H1")[0], 11);
  // 'H' has 7 + 7 + 3 lit pixels, '1' 2 + 7 + 3 - 1 (stem shared with the base) ... count, not shape:
  EXPECT_EQ(lit(im, 2, 3, 5, 7), 17);
  EXPECT_GT(lit(im, 8, 3, 5, 7), 8);
  EXPECT_EQ(lit(im, 0, 0, 64, 16), lit(im, 2, 3, 11, 7));  // nothing outside the text
  // Lower case is drawn as upper case; unknown characters as '?'.
  Image a = blank(8, 8), b = blank(8, 8), q = blank(8, 8), u = blank(8, 8);
  draw_text(a, 0, 0, "a", {255, 255, 255, 255});
  draw_text(b, 0, 0, "A", {255, 255, 255, 255});
  draw_text(q, 0, 0, "?", {255, 255, 255, 255});
  draw_text(u, 0, 0, "\x01", {255, 255, 255, 255});
  EXPECT_EQ(a.rgba, b.rgba);
  EXPECT_EQ(q.rgba, u.rgba);
  // Scale 2 quadruples the lit pixels; clipping at the border does not crash.
  Image big = blank(32, 32);
  draw_text(big, 0, 0, "H", {255, 255, 255, 255}, 2);
  EXPECT_EQ(lit(big, 0, 0, 32, 32), 4 * 17);
  draw_text(big, 30, 30, "HUD", {255, 255, 255, 255}, 3);
  draw_text(big, -5, -5, "HUD", {255, 255, 255, 255});
}

TEST(Hud, DigitsAreDistinct) {
  std::vector<std::vector<uint8_t>> seen;
  for (char c : std::string("0123456789")) {
    Image im = blank(6, 8);
    draw_text(im, 0, 0, std::string(1, c), {255, 255, 255, 255});
    for (const auto& s : seen) EXPECT_NE(s, im.rgba) << c;
    seen.push_back(im.rgba);
  }
}

TEST(Hud, LinesNameRatesAgesDevicesEyesAndSide) {
  HudInfo info;
  info.title = "site";
  info.scene = "room";
  info.fps = 59.94;
  info.frame_time_ms = 4.2;
  info.head_age_ms = 12.0;
  info.devices = {{"touch", true, "streaming 75.0 Hz"}, {"head", false, "reconnecting"}};
  info.eyes = {Vec3(0.1, 0.2, 1.5), Vec3(0, 0.1, -2.2)};
  info.eye_sources = {"tracked", "spectator"};
  info.active_side = Side::kFront;
  const auto lines = hud_lines(info);
  std::string all;
  for (const auto& l : lines) all += l + "\n";
  EXPECT_NE(all.find("59.9 fps"), std::string::npos) << all;
  EXPECT_NE(all.find("head age 12 ms"), std::string::npos) << all;
  EXPECT_NE(all.find("touch age -"), std::string::npos) << all;
  EXPECT_NE(all.find("ok   touch: streaming 75.0 Hz"), std::string::npos) << all;
  EXPECT_NE(all.find("DOWN head: reconnecting"), std::string::npos) << all;
  EXPECT_NE(all.find("front eye (+0.10, +0.20, +1.50) tracked"), std::string::npos) << all;
  EXPECT_NE(all.find("active side front"), std::string::npos) << all;

  const Image panel = render_hud_image(lines, 2);
  int widest = 0;
  for (const auto& l : lines) widest = std::max(widest, text_size_px(l, 2)[0]);
  EXPECT_GE(panel.width, widest);
  EXPECT_GE(panel.height, int(lines.size()) * kGlyphHeight * 2);
  EXPECT_EQ(panel.pixel(panel.width - 1, panel.height - 1)[3], 170);  // translucent panel
}

}  // namespace
}  // namespace fog::viewer
