// The LMS200 driver: a ScanSource that opens a serial port (a /dev/tty*, a pty of the emulator, or
// a USB-RS422 adapter named by vendor:product[:serial]), finds the scanner's baud rate, configures
// it and streams scans on its own thread, reconnecting with back-off after errors or an unplug.
// Configuration fields (installation `touch.scanner`): docs/lms200.md.
#pragma once

#include <memory>
#include <string>

#include "fog/core/config.hpp"
#include "fog/core/time.hpp"
#include "fog/touch/scan.hpp"

namespace fog::touch {

// Per-operation timeouts of the session (generous against a loaded host; the manual's figures are
// in docs/lms200.md).
inline constexpr Duration kLmsAckTimeout = std::chrono::milliseconds(500);  // manual: 60 ms
inline constexpr Duration kLmsReplyTimeout = std::chrono::milliseconds(1500);
inline constexpr Duration kLmsModeSwitchTimeout = std::chrono::seconds(3);
inline constexpr Duration kLmsConfigWriteTimeout = std::chrono::seconds(15);  // EEPROM write
inline constexpr Duration kLmsProbeTimeout = std::chrono::milliseconds(300);  // per baud probe
// No valid scan for this long while streaming = the link is dead: reconnect.
inline constexpr Duration kLmsStreamTimeout = std::chrono::milliseconds(1500);
inline constexpr int kLmsRequestTries = 3;  // sends of one request before the session restarts

struct Lms200Options {
  std::string port = "/dev/ttyUSB0";  // a device path, or "usb:VID:PID[:SERIAL]" (hex ids)
  int baud = 500000;                  // streaming rate: 9600, 19200, 38400 or 500000
  int fov_deg = 180;                  // 100 or 180
  double resolution_deg = 0.5;        // 1 (75 Hz), 0.5 (interlaced, 37.5 Hz) or 0.25 (100 deg, 18.75 Hz)
  std::string units = "mm";           // "mm" (8 m range) or "cm" (80 m range)
  bool realtime_index = true;         // enable the scan index so lost scans are counted exactly
  bool configure = true;              // false: keep the scanner's variant/units, only stream
  double backoff_initial_s = 0.1;     // first reconnect delay; doubles per failure
  double backoff_max_s = 2.0;         // reconnect delay cap
  std::string sysfs_root = "/sys";    // where usb: ports are looked up (tests use a fake tree)
};

// Reads the installation's `touch.scanner` section (port, baud, fov_deg, resolution_deg, units,
// usb, realtime_index, backoff_initial_s, backoff_max_s); errors go to the section's Diagnostics
// with their JSON path. `usb` ("VID:PID[:SERIAL]") overrides `port`. Fields the section has that
// belong to others (placement, driver) are left for the caller to read or allow.
void parse_lms200_options(JsonObject& scanner_section, Lms200Options& out);
// Validates values combined (baud supported, 0.25 deg needs 100 deg, ...).
Status validate_lms200_options(const Lms200Options& options);

// The driver session. start() fails only on invalid options; a missing port is retried with back-off
// (stats().state says "waiting for port"). Scans arrive on the driver's thread.
std::unique_ptr<ScanSource> make_lms200_source(const Lms200Options& options);

}  // namespace fog::touch
