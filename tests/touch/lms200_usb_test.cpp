// USB adapter naming and the sysfs lookup (on a fake sysfs tree shaped like the kernel's).
#include <gtest/gtest.h>

#include "fog/test/support.hpp"
#include "fog/touch/lms200_source.hpp"
#include "fog/touch/usb_adapter.hpp"

namespace fog::touch {
namespace {

namespace fs = std::filesystem;

TEST(Lms200Usb, ParsesSpecs) {
  auto a = parse_usb_spec("usb:0403:6001");
  ASSERT_TRUE(a) << a.error().message;
  EXPECT_EQ(a->vendor_id, 0x0403);
  EXPECT_EQ(a->product_id, 0x6001);
  EXPECT_TRUE(a->serial.empty());
  auto b = parse_usb_spec("0403:6001:FT:12");  // a serial may contain ':'
  ASSERT_TRUE(b);
  EXPECT_EQ(b->serial, "FT:12");
  EXPECT_EQ(to_string(*a), "usb:0403:6001");
  EXPECT_FALSE(parse_usb_spec("usb:0403"));
  EXPECT_FALSE(parse_usb_spec("usb:xyz:6001"));
  EXPECT_FALSE(parse_usb_spec("usb:12345:6001"));
  EXPECT_FALSE(parse_usb_spec("usb:0403:6001:"));
  EXPECT_TRUE(is_usb_spec("usb:1:2"));
  EXPECT_FALSE(is_usb_spec("/dev/ttyUSB0"));
}

// Builds /sys/class/tty/<tty>/device -> devices/.../<usbdev>/<intf>/<tty> like usb-serial does.
void add_adapter(const fs::path& root, const std::string& tty, const std::string& usbdev, const std::string& vid,
                 const std::string& pid, const std::string& serial) {
  const fs::path dev = root / "devices/pci0000:00/usb1" / usbdev;
  const fs::path port = dev / (usbdev + ":1.0") / tty;
  fs::create_directories(port);
  fog::test::write_text(dev / "idVendor", vid + "\n");
  fog::test::write_text(dev / "idProduct", pid + "\n");
  if (!serial.empty()) fog::test::write_text(dev / "serial", serial + "\n");
  fs::create_directories(root / "class/tty" / tty);
  fs::create_symlink(port, root / "class/tty" / tty / "device");
}

TEST(Lms200Usb, FindsTtyBySysfs) {
  fog::test::TempDir tmp;
  const fs::path root = tmp.path();
  add_adapter(root, "ttyUSB1", "1-2", "0403", "6001", "FTB");
  add_adapter(root, "ttyUSB0", "1-1", "0403", "6001", "FTA");
  add_adapter(root, "ttyUSB2", "1-3", "067b", "2303", "");
  fs::create_directories(root / "class/tty/ttyS0");  // no device link: not USB

  const auto all = list_usb_ttys(root);
  ASSERT_EQ(all.size(), 3u);
  EXPECT_EQ(all[0].device, "/dev/ttyUSB0");
  EXPECT_EQ(all[0].adapter.serial, "FTA");

  auto by_serial = find_usb_tty(*parse_usb_spec("usb:0403:6001:FTB"), root);
  ASSERT_TRUE(by_serial) << by_serial.error().message;
  EXPECT_EQ(*by_serial, "/dev/ttyUSB1");
  auto any = find_usb_tty(*parse_usb_spec("usb:0403:6001"), root);
  ASSERT_TRUE(any);
  EXPECT_EQ(*any, "/dev/ttyUSB0");
  auto pl = find_usb_tty(*parse_usb_spec("usb:067b:2303"), root);
  ASSERT_TRUE(pl);
  EXPECT_EQ(*pl, "/dev/ttyUSB2");
  auto none = find_usb_tty(*parse_usb_spec("usb:1234:5678"), root);
  ASSERT_FALSE(none);
  EXPECT_NE(none.error().message.find("/dev/ttyUSB0 = usb:0403:6001:FTA"), std::string::npos) << none.error().message;
}

TEST(Lms200Options, ParsesScannerSection) {
  const Json j = Json::parse(R"({"usb": "0403:6001:FTA", "baud": 38400, "fov_deg": 100,
                                 "resolution_deg": 0.25, "units": "cm", "placement": {}})");
  Diagnostics diag("installation.json");
  JsonObject section(j, "touch.scanner", diag);
  Lms200Options o;
  parse_lms200_options(section, o);
  section.allow("placement");
  section.finish();
  ASSERT_TRUE(diag.ok()) << diag.to_string();
  EXPECT_EQ(o.port, "usb:0403:6001:FTA");
  EXPECT_EQ(o.baud, 38400);
  EXPECT_EQ(o.fov_deg, 100);
  EXPECT_DOUBLE_EQ(o.resolution_deg, 0.25);
  EXPECT_EQ(o.units, "cm");
  EXPECT_TRUE(validate_lms200_options(o));
}

TEST(Lms200Options, ReportsBadFields) {
  const Json j = Json::parse(R"({"baud": 115200, "fov_deg": 180, "resolution_deg": 0.25, "units": "m",
                                 "usb": "zz", "prot": "/dev/x"})");
  Diagnostics diag("installation.json");
  JsonObject section(j, "touch.scanner", diag);
  Lms200Options o;
  parse_lms200_options(section, o);
  section.finish();
  const std::string all = diag.to_string();
  for (const char* field : {"touch.scanner.baud", "touch.scanner.resolution_deg", "touch.scanner.units",
                            "touch.scanner.usb", "touch.scanner.prot: unknown field (did you mean \"port\"?)"}) {
    EXPECT_NE(all.find(field), std::string::npos) << field << " in\n" << all;
  }
  Lms200Options bad;
  bad.fov_deg = 180;
  bad.resolution_deg = 0.25;
  EXPECT_FALSE(validate_lms200_options(bad));
}

}  // namespace
}  // namespace fog::touch
