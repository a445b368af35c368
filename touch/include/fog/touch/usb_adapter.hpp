// Naming a scanner by its USB-RS422 adapter (vendor:product[:serial]) instead of a /dev/ttyUSB*
// path that changes after a replug: parse the name, map it to the current tty node through sysfs,
// and follow hot-plug events through libusb.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "fog/core/result.hpp"

namespace fog::touch {

struct UsbAdapterSpec {
  uint16_t vendor_id = 0;
  uint16_t product_id = 0;
  std::string serial;  // empty = any
};

// "usb:0403:6001" or "usb:0403:6001:FT1234" (the "usb:" prefix optional, ids hex). Errors name the
// part that is wrong.
Result<UsbAdapterSpec> parse_usb_spec(const std::string& text);
bool is_usb_spec(const std::string& port);  // starts with "usb:"
std::string to_string(const UsbAdapterSpec& spec);

struct UsbTty {
  std::filesystem::path device;  // /dev/ttyUSB0
  UsbAdapterSpec adapter;        // what the device reports (serial filled in)
};

// Every tty of a USB serial adapter under `sysfs_root` (/sys/class/tty/* whose device is a USB
// interface), with the adapter's ids read from the parent USB device. Thread-safe (reads files).
std::vector<UsbTty> list_usb_ttys(const std::filesystem::path& sysfs_root = "/sys");
// The tty of the adapter matching `spec`; an error lists what was found instead. When several
// match, the lowest device name wins (and the error-free result says so via log).
Result<std::filesystem::path> find_usb_tty(const UsbAdapterSpec& spec,
                                           const std::filesystem::path& sysfs_root = "/sys");

// Watches libusb hot-plug events for the adapter; `on_change(arrived)` runs on the watcher's
// thread. Where libusb has no hot-plug support the watcher polls the bus once a second instead.
class UsbHotplugWatcher {
 public:
  static Result<std::unique_ptr<UsbHotplugWatcher>> create(const UsbAdapterSpec& spec,
                                                           std::function<void(bool arrived)> on_change);
  ~UsbHotplugWatcher();
  UsbHotplugWatcher(const UsbHotplugWatcher&) = delete;
  UsbHotplugWatcher& operator=(const UsbHotplugWatcher&) = delete;
  // Whether a matching adapter is on the bus now (libusb enumeration).
  bool present() const;

 private:
  struct Impl;
  explicit UsbHotplugWatcher(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace fog::touch
