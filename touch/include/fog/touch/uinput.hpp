// A Linux uinput device fed by the live touches: a direct multitouch screen (protocol B: slots,
// tracking ids, INPUT_PROP_DIRECT, BTN_TOUCH, ABS_MT_POSITION_X/Y in the output's pixels with its
// resolution), or a single absolute pointer with a left button for applications that only take a
// mouse. Where /dev/uinput is missing or not writable, create() says what to do (docs/udev/).
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "fog/core/result.hpp"
#include "fog/touch/pipeline.hpp"

namespace fog::touch {

struct UinputOptions {
  bool enabled = false;  // the installation (or --uinput / --mouse) turns it on
  bool mouse = false;    // single pointer (first touch) instead of multitouch
  std::string device_path = "/dev/uinput";
  std::string name = "fogscreen touch";    // the input device's name (udev, xinput, libinput)
  std::array<int, 2> size_px{1920, 1080};  // the output the touches map onto (ABS ranges)
  int max_slots = 10;                      // simultaneous touches reported (protocol B slots)
};

// Writes events for each frame. Not thread-safe (one thread feeds it).
class UinputDevice {
 public:
  // Creates the device. `film_size_m` gives the resolution (pixels per mm). On error the message
  // names the device path, the reason and the fix (udev rule / modprobe uinput).
  static Result<std::unique_ptr<UinputDevice>> create(const UinputOptions& options,
                                                      const std::array<double, 2>& film_size_m);
  ~UinputDevice();
  UinputDevice(const UinputDevice&) = delete;
  UinputDevice& operator=(const UinputDevice&) = delete;

  // Reports the live touches of one scan (a SYN_REPORT when anything changed).
  Status update(const std::vector<TouchPoint>& touches);
  // The /dev/input/eventN node created (empty if the kernel did not say).
  std::string devnode() const;

 private:
  struct Impl;
  explicit UinputDevice(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// The message for a uinput open failure (errno `err`) on `path`: what happened and what to do.
std::string uinput_error_message(const std::string& path, int err);

}  // namespace fog::touch
