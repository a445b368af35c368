// USB-RS422 adapter lookup through sysfs and hot-plug through libusb (see usb_adapter.hpp).
#include "fog/touch/usb_adapter.hpp"

// libusb.h declares zero-sized arrays (a C idiom) that -Wpedantic rejects in C++.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpedantic"
#include <libusb.h>
#pragma GCC diagnostic pop

#include <algorithm>
#include <atomic>
#include <charconv>
#include <fstream>
#include <mutex>
#include <thread>

#include "fog/core/log.hpp"
#include "fog/core/strings.hpp"

namespace fog::touch {
namespace {

namespace fs = std::filesystem;

// libusb event handling slice; bounds how long ~UsbHotplugWatcher waits.
constexpr int kEventSliceMs = 100;
// Where libusb has no hot-plug support, the bus is enumerated this often.
constexpr std::chrono::milliseconds kPollInterval{1000};

bool parse_hex16(std::string_view s, uint16_t& out) {
  if (s.empty() || s.size() > 4) return false;
  unsigned v = 0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v, 16);
  if (r.ec != std::errc() || r.ptr != s.data() + s.size()) return false;
  out = static_cast<uint16_t>(v);
  return true;
}

std::string read_line(const fs::path& p) {
  std::ifstream in(p);
  std::string s;
  std::getline(in, s);
  return std::string(trim(s));
}

}  // namespace

bool is_usb_spec(const std::string& port) { return starts_with(port, "usb:"); }

Result<UsbAdapterSpec> parse_usb_spec(const std::string& text) {
  std::string_view s = text;
  if (starts_with(s, "usb:")) s.remove_prefix(4);
  std::vector<std::string_view> parts;
  size_t begin = 0;
  for (size_t i = 0; i <= s.size(); ++i) {
    if (i == s.size() || (s[i] == ':' && parts.size() < 2)) {
      parts.push_back(s.substr(begin, i - begin));
      begin = i + 1;
    }
  }
  const std::string where = "USB adapter \"" + text + "\"";
  if (parts.size() < 2) return Error(where + ": expected usb:VID:PID[:SERIAL] (hex ids)");
  UsbAdapterSpec spec;
  if (!parse_hex16(parts[0], spec.vendor_id))
    return Error(where + ": vendor id \"" + std::string(parts[0]) + "\" is not 1-4 hex digits");
  if (!parse_hex16(parts[1], spec.product_id))
    return Error(where + ": product id \"" + std::string(parts[1]) + "\" is not 1-4 hex digits");
  if (parts.size() == 3) {
    spec.serial = std::string(parts[2]);
    if (spec.serial.empty()) return Error(where + ": empty serial after the last ':'");
  }
  return spec;
}

std::string to_string(const UsbAdapterSpec& spec) {
  char ids[16];
  std::snprintf(ids, sizeof ids, "%04x:%04x", spec.vendor_id, spec.product_id);
  return "usb:" + std::string(ids) + (spec.serial.empty() ? "" : ":" + spec.serial);
}

std::vector<UsbTty> list_usb_ttys(const fs::path& sysfs_root) {
  std::vector<UsbTty> out;
  std::error_code ec;
  const fs::path class_dir = sysfs_root / "class" / "tty";
  for (const auto& entry : fs::directory_iterator(class_dir, ec)) {
    const fs::path device = entry.path() / "device";
    if (!fs::exists(device, ec)) continue;
    fs::path dir = fs::canonical(device, ec);
    if (ec) continue;
    // The usb-serial port (or the ACM interface) sits below the USB device that has the ids.
    const fs::path root = fs::canonical(sysfs_root, ec);
    for (int depth = 0; depth < 8 && !dir.empty() && dir != root && dir != dir.root_path(); ++depth) {
      if (fs::exists(dir / "idVendor", ec) && fs::exists(dir / "idProduct", ec)) {
        UsbTty tty;
        tty.device = fs::path("/dev") / entry.path().filename();
        if (parse_hex16(read_line(dir / "idVendor"), tty.adapter.vendor_id) &&
            parse_hex16(read_line(dir / "idProduct"), tty.adapter.product_id)) {
          if (fs::exists(dir / "serial", ec)) tty.adapter.serial = read_line(dir / "serial");
          out.push_back(std::move(tty));
        }
        break;
      }
      dir = dir.parent_path();
    }
  }
  std::sort(out.begin(), out.end(), [](const UsbTty& a, const UsbTty& b) { return a.device < b.device; });
  return out;
}

Result<fs::path> find_usb_tty(const UsbAdapterSpec& spec, const fs::path& sysfs_root) {
  const auto ttys = list_usb_ttys(sysfs_root);
  std::vector<const UsbTty*> matches;
  for (const auto& t : ttys) {
    if (t.adapter.vendor_id == spec.vendor_id && t.adapter.product_id == spec.product_id &&
        (spec.serial.empty() || t.adapter.serial == spec.serial)) {
      matches.push_back(&t);
    }
  }
  if (matches.empty()) {
    std::string found;
    for (const auto& t : ttys) found += (found.empty() ? "" : ", ") + t.device.string() + " = " + to_string(t.adapter);
    return Error(to_string(spec) + ": no such USB serial adapter (found: " + (found.empty() ? "none" : found) + ")");
  }
  if (matches.size() > 1) {
    log().warn("{}: {} adapters match; using {} (name the serial to choose)", to_string(spec), matches.size(),
               matches.front()->device.string());
  }
  return matches.front()->device;
}

// ---- hot-plug ----

struct UsbHotplugWatcher::Impl {
  UsbAdapterSpec spec;
  std::function<void(bool)> on_change;
  libusb_context* ctx = nullptr;
  libusb_hotplug_callback_handle handle{};
  bool hotplug = false;
  std::atomic<bool> run{true};
  std::thread thread;
  std::atomic<bool> last_present{false};

  bool enumerate_present() const {
    libusb_device** list = nullptr;
    const ssize_t n = libusb_get_device_list(ctx, &list);
    bool found = false;
    for (ssize_t i = 0; i < n && !found; ++i) {
      libusb_device_descriptor d{};
      if (libusb_get_device_descriptor(list[i], &d) == 0) {
        found = d.idVendor == spec.vendor_id && d.idProduct == spec.product_id;
      }
    }
    if (list) libusb_free_device_list(list, 1);
    return found;
  }

  static int LIBUSB_CALL on_event(libusb_context*, libusb_device*, libusb_hotplug_event event, void* user) {
    auto* self = static_cast<Impl*>(user);
    const bool arrived = event == LIBUSB_HOTPLUG_EVENT_DEVICE_ARRIVED;
    self->last_present = arrived;
    if (self->on_change) self->on_change(arrived);
    return 0;  // stay registered
  }

  void loop() {
    while (run.load()) {
      if (hotplug) {
        timeval tv{0, kEventSliceMs * 1000};
        libusb_handle_events_timeout_completed(ctx, &tv, nullptr);
      } else {
        const bool p = enumerate_present();
        if (p != last_present.exchange(p) && on_change) on_change(p);
        std::this_thread::sleep_for(kPollInterval);
      }
    }
  }

  ~Impl() {
    run = false;
    if (thread.joinable()) thread.join();
    if (ctx) {
      if (hotplug) libusb_hotplug_deregister_callback(ctx, handle);
      libusb_exit(ctx);
    }
  }
};

UsbHotplugWatcher::UsbHotplugWatcher(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
UsbHotplugWatcher::~UsbHotplugWatcher() = default;

Result<std::unique_ptr<UsbHotplugWatcher>> UsbHotplugWatcher::create(const UsbAdapterSpec& spec,
                                                                     std::function<void(bool)> on_change) {
  auto impl = std::make_unique<Impl>();
  impl->spec = spec;
  impl->on_change = std::move(on_change);
  if (const int r = libusb_init(&impl->ctx); r != 0) {
    impl->ctx = nullptr;
    return Error(to_string(spec) + ": libusb_init: " + libusb_error_name(r));
  }
  impl->last_present = impl->enumerate_present();
  if (libusb_has_capability(LIBUSB_CAP_HAS_HOTPLUG)) {
    const int r = libusb_hotplug_register_callback(
        impl->ctx,
        static_cast<libusb_hotplug_event>(LIBUSB_HOTPLUG_EVENT_DEVICE_ARRIVED | LIBUSB_HOTPLUG_EVENT_DEVICE_LEFT),
        LIBUSB_HOTPLUG_NO_FLAGS, spec.vendor_id, spec.product_id, LIBUSB_HOTPLUG_MATCH_ANY, &Impl::on_event, impl.get(),
        &impl->handle);
    impl->hotplug = r == LIBUSB_SUCCESS;
  }
  Impl* raw = impl.get();
  impl->thread = std::thread([raw] { raw->loop(); });
  return std::unique_ptr<UsbHotplugWatcher>(new UsbHotplugWatcher(std::move(impl)));
}

bool UsbHotplugWatcher::present() const { return impl_->enumerate_present(); }

}  // namespace fog::touch
