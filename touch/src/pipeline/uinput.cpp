#include "fog/touch/uinput.hpp"

#include <fcntl.h>
#include <libevdev/libevdev-uinput.h>
#include <libevdev/libevdev.h>
#include <linux/input.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <map>

namespace fog::touch {
namespace {

constexpr int kMmPerM = 1000;

int to_px(double norm, int size_px) {
  return std::clamp(static_cast<int>(std::lround(norm * (size_px - 1))), 0, size_px - 1);
}

}  // namespace

std::string uinput_error_message(const std::string& path, int err) {
  std::string msg = "uinput: cannot open " + path + " (" + std::strerror(err) + "): ";
  if (err == ENOENT || err == ENODEV) {
    msg +=
        "the uinput kernel module is not loaded; run `sudo modprobe uinput` (and add `uinput` to "
        "/etc/modules-load.d/ to load it at boot)";
  } else if (err == EACCES || err == EPERM || err == EROFS) {
    msg +=
        "no write permission; install docs/udev/99-fogscreen-uinput.rules into /etc/udev/rules.d/, "
        "add the exhibit user to the `uinput` group (sudo groupadd --system uinput; sudo usermod -aG uinput USER), run "
        "`sudo udevadm control --reload && sudo "
        "udevadm trigger /dev/uinput` and log in again";
  } else {
    msg += "see docs/touch.md (uinput)";
  }
  return msg + "; the other touch outputs keep running";
}

struct UinputDevice::Impl {
  UinputOptions o;
  int fd = -1;
  libevdev* dev = nullptr;
  libevdev_uinput* uidev = nullptr;
  std::map<uint32_t, int> slot_of;  // touch id -> slot (multitouch)
  uint32_t pointer_id = 0;          // the touch driving the mouse pointer; 0 = none
  bool touching = false;

  ~Impl() {
    if (uidev) libevdev_uinput_destroy(uidev);
    if (dev) libevdev_free(dev);
    if (fd >= 0) close(fd);
  }
  void write(unsigned type, unsigned code, int value) { libevdev_uinput_write_event(uidev, type, code, value); }
};

UinputDevice::UinputDevice(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
UinputDevice::~UinputDevice() = default;

Result<std::unique_ptr<UinputDevice>> UinputDevice::create(const UinputOptions& o,
                                                           const std::array<double, 2>& film_m) {
  auto impl = std::make_unique<Impl>();
  impl->o = o;
  impl->fd = open(o.device_path.c_str(), O_RDWR | O_CLOEXEC);
  if (impl->fd < 0) return Error(uinput_error_message(o.device_path, errno));
  impl->dev = libevdev_new();
  libevdev* d = impl->dev;
  libevdev_set_name(d, o.name.c_str());
  libevdev_set_id_bustype(d, BUS_VIRTUAL);
  // Units per millimetre of film, so libinput knows the physical size.
  int res_x = std::max(1, static_cast<int>(std::lround(o.size_px[0] / (film_m[0] * kMmPerM))));
  int res_y = std::max(1, static_cast<int>(std::lround(o.size_px[1] / (film_m[1] * kMmPerM))));
  input_absinfo ax{0, 0, o.size_px[0] - 1, 0, 0, res_x};
  input_absinfo ay{0, 0, o.size_px[1] - 1, 0, 0, res_y};
  libevdev_enable_event_type(d, EV_KEY);
  libevdev_enable_event_type(d, EV_ABS);
  libevdev_enable_event_code(d, EV_ABS, ABS_X, &ax);
  libevdev_enable_event_code(d, EV_ABS, ABS_Y, &ay);
  if (o.mouse) {
    libevdev_enable_event_code(d, EV_KEY, BTN_LEFT, nullptr);
    libevdev_enable_event_code(d, EV_KEY, BTN_RIGHT, nullptr);  // makes udev call it a mouse
  } else {
    libevdev_enable_property(d, INPUT_PROP_DIRECT);
    libevdev_enable_event_code(d, EV_KEY, BTN_TOUCH, nullptr);
    input_absinfo slot{0, 0, std::max(1, o.max_slots) - 1, 0, 0, 0};
    input_absinfo tid{0, 0, 65535, 0, 0, 0};
    libevdev_enable_event_code(d, EV_ABS, ABS_MT_SLOT, &slot);
    libevdev_enable_event_code(d, EV_ABS, ABS_MT_TRACKING_ID, &tid);
    libevdev_enable_event_code(d, EV_ABS, ABS_MT_POSITION_X, &ax);
    libevdev_enable_event_code(d, EV_ABS, ABS_MT_POSITION_Y, &ay);
  }
  int rc = libevdev_uinput_create_from_device(d, impl->fd, &impl->uidev);
  if (rc < 0) return Error(uinput_error_message(o.device_path, -rc));
  return std::unique_ptr<UinputDevice>(new UinputDevice(std::move(impl)));
}

std::string UinputDevice::devnode() const {
  const char* node = libevdev_uinput_get_devnode(impl_->uidev);
  return node ? node : "";
}

Status UinputDevice::update(const std::vector<TouchPoint>& touches) {
  auto& d = *impl_;
  const int w = d.o.size_px[0], h = d.o.size_px[1];
  if (d.o.mouse) {
    const TouchPoint* p = nullptr;
    for (const auto& t : touches) {
      if (t.id == d.pointer_id) p = &t;
    }
    if (!p && !touches.empty()) p = &touches.front();  // the pointer follows the oldest touch
    if (p) {
      d.write(EV_ABS, ABS_X, to_px(p->position_norm.x(), w));
      d.write(EV_ABS, ABS_Y, to_px(p->position_norm.y(), h));
      if (!d.touching) d.write(EV_KEY, BTN_LEFT, 1);
      d.touching = true;
      d.pointer_id = p->id;
      d.write(EV_SYN, SYN_REPORT, 0);
    } else if (d.touching) {
      d.write(EV_KEY, BTN_LEFT, 0);
      d.touching = false;
      d.pointer_id = 0;
      d.write(EV_SYN, SYN_REPORT, 0);
    }
    return {};
  }
  bool changed = false;
  // Lifted touches free their slots first, so a new touch in the same scan can reuse one.
  for (auto it = d.slot_of.begin(); it != d.slot_of.end();) {
    bool alive = std::any_of(touches.begin(), touches.end(), [&](const TouchPoint& t) { return t.id == it->first; });
    if (alive) {
      ++it;
      continue;
    }
    d.write(EV_ABS, ABS_MT_SLOT, it->second);
    d.write(EV_ABS, ABS_MT_TRACKING_ID, -1);
    it = d.slot_of.erase(it);
    changed = true;
  }
  const TouchPoint* first = nullptr;
  for (const auto& t : touches) {
    auto it = d.slot_of.find(t.id);
    int slot;
    if (it == d.slot_of.end()) {
      slot = -1;
      for (int s = 0; s < std::max(1, d.o.max_slots) && slot < 0; ++s) {
        bool used = false;
        for (auto& kv : d.slot_of) used = used || kv.second == s;
        if (!used) slot = s;
      }
      if (slot < 0) continue;  // more touches than slots: the extra ones are not reported
      d.slot_of[t.id] = slot;
      d.write(EV_ABS, ABS_MT_SLOT, slot);
      d.write(EV_ABS, ABS_MT_TRACKING_ID, static_cast<int>(t.id & 0xFFFF));
    } else {
      slot = it->second;
      d.write(EV_ABS, ABS_MT_SLOT, slot);
    }
    d.write(EV_ABS, ABS_MT_POSITION_X, to_px(t.position_norm.x(), w));
    d.write(EV_ABS, ABS_MT_POSITION_Y, to_px(t.position_norm.y(), h));
    if (!first) first = &t;
    changed = true;
  }
  bool touching = !d.slot_of.empty();
  if (touching != d.touching) {
    d.write(EV_KEY, BTN_TOUCH, touching ? 1 : 0);
    d.touching = touching;
    changed = true;
  }
  if (first) {
    // Single-touch emulation for clients that read only ABS_X/Y.
    d.write(EV_ABS, ABS_X, to_px(first->position_norm.x(), w));
    d.write(EV_ABS, ABS_Y, to_px(first->position_norm.y(), h));
  }
  if (changed) d.write(EV_SYN, SYN_REPORT, 0);
  return {};
}

}  // namespace fog::touch
