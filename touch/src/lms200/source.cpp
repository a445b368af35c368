// The LMS200 driver session (see lms200_source.hpp): detect the rate, configure, stream, reconnect.
#include "fog/touch/lms200_source.hpp"

#include <atomic>
#include <cmath>
#include <cstring>
#include <deque>
#include <mutex>
#include <thread>

#include "fog/core/log.hpp"
#include "fog/core/strings.hpp"
#include "fog/core/units.hpp"
#include "fog/touch/lms200_protocol.hpp"
#include "fog/touch/serial_port.hpp"
#include "fog/touch/usb_adapter.hpp"

namespace fog::touch {
namespace {

using namespace lms200;

// How long one read waits; bounds how late stop() and the watchdog react.
constexpr Duration kReadSlice = std::chrono::milliseconds(20);
// A session that streamed at least this long resets the reconnect back-off.
constexpr Duration kHealthySession = std::chrono::seconds(2);
// Window of the measured scan rate.
constexpr Duration kRateWindow = std::chrono::seconds(1);
constexpr size_t kReadBuffer = 8192;

const int kSupportedBauds[] = {9600, 19200, 38400, 500000};

class SessionError {
 public:
  static Error make(const std::string& port, const std::string& what) { return Error(port + ": " + what); }
};

class Lms200Source final : public ScanSource {
 public:
  explicit Lms200Source(Lms200Options options) : options_(std::move(options)) {
    variant_.fov_deg = options_.fov_deg;
    variant_.resolution_cdeg = static_cast<int>(std::lround(options_.resolution_deg * 100));
    stats_.state = "stopped";
  }
  ~Lms200Source() override { stop(); }

  Status start(Callback on_scan) override {
    if (auto s = validate_lms200_options(options_); !s) return s;
    if (running_.load()) return Error("LMS200 on " + options_.port + ": already started");
    callback_ = std::move(on_scan);
    running_ = true;
    thread_ = std::thread([this] { run(); });
    return Status::Ok();
  }

  void stop() override {
    running_ = false;
    if (thread_.joinable()) thread_.join();
    std::lock_guard lock(mutex_);
    stats_.connected = false;
    stats_.state = "stopped";
  }

  ScanStats stats() const override {
    std::lock_guard lock(mutex_);
    return stats_;
  }

  std::string describe() const override {
    return "LMS200 on " + options_.port + " at " + std::to_string(options_.baud) + " baud";
  }

 private:
  // ---- plumbing ----
  void set_state(const std::string& state, bool connected) {
    std::lock_guard lock(mutex_);
    stats_.state = state;
    stats_.connected = connected;
  }

  // Sleeps `d`, or less when stopped or when the adapter was just plugged in.
  void sleep_interruptible(Duration d) {
    const Time until = now() + d;
    while (running_.load() && now() < until && !plugged_in_.exchange(false)) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }

  void publish_parser_counters() {
    const auto& c = parser_.counters();
    std::lock_guard lock(mutex_);
    stats_.telegrams = base_.telegrams + c.telegrams;
    stats_.crc_errors = base_.crc_errors + c.crc_errors;
    stats_.resyncs = base_.resyncs + c.resyncs;
    stats_.timeouts = base_.timeouts + c.timeouts;
  }

  void retire_parser() {
    const auto& c = parser_.counters();
    base_.telegrams += c.telegrams;
    base_.crc_errors += c.crc_errors;
    base_.resyncs += c.resyncs;
    base_.timeouts += c.timeouts;
    parser_ = StreamParser(true);
  }

  // Reads once (up to `timeout`) and parses; telegrams go to `inbox_` or, while streaming, to scans.
  Status pump(Duration timeout) {
    uint8_t buf[kReadBuffer];
    const Time before = now();
    auto n = port_->read(buf, sizeof buf, timeout);
    if (!n) return n.error();
    const Time at = now();
    StreamParser::Handlers h;
    h.on_telegram = [this](const Telegram& t, Time last) {
      if (t.command == kReplyValues) {
        saw_values_ = true;
        if (streaming_) {
          on_values(t, last);
          return;
        }
      }
      if (t.command == kReplyPowerOn) log().info("{}: power-on telegram", port_->path());
      inbox_.push_back(t);
    };
    h.on_ack = [this](bool ack, Time) { (ack ? acks_ : naks_)++; };
    if (*n == 0) {
      // The line was silent for the whole wait (not merely this thread late): a stall, if mid-telegram.
      parser_.idle(std::min(at, before + timeout));
      publish_parser_counters();
      return Status::Ok();
    }
    parser_.feed(buf, *n, at, h);
    publish_parser_counters();
    return Status::Ok();
  }

  void clear_input() {
    port_->flush_input();
    parser_.reset();
    inbox_.clear();
    acks_ = naks_ = 0;
  }

  // Sends a request and waits for its ACK and the reply `reply_command` (a 0x92 reply is an error).
  Result<Telegram> request(uint8_t command, const std::vector<uint8_t>& data, uint8_t reply_command,
                           Duration reply_timeout) {
    const auto bytes = encode_request(command, data);
    std::string last_error = "no answer";
    for (int attempt = 0; attempt < kLmsRequestTries && running_.load(); ++attempt) {
      // Drivers flush before each request so a stale reply is never taken for this one; not while
      // the scanner streams, though: a flush mid-telegram leaves its tail, whose 0x06 / 0x15 bytes
      // would read as ACK / NAK. In sync, the parser tells them apart.
      if (!saw_values_) clear_input();
      inbox_.clear();
      acks_ = naks_ = 0;
      if (auto s = port_->write(bytes.data(), bytes.size()); !s) return s.error();
      Time deadline = now() + kLmsAckTimeout;
      bool acked = false;
      while (running_.load() && now() < deadline) {
        if (auto s = pump(kReadSlice); !s) return s.error();
        if (naks_ > 0) break;
        if (acks_ > 0 && !acked) {
          acked = true;
          deadline = now() + reply_timeout;
        }
        for (auto& t : inbox_) {
          if (t.command == reply_command) return t;
          if (t.command == kReplyUnknown) {
            return SessionError::make(port_->path(), "scanner refused command 0x" + hex(command));
          }
        }
        inbox_.clear();
      }
      last_error = naks_ > 0 ? "NAK" : acked ? "no reply" : "no ACK";
    }
    return SessionError::make(port_->path(), "command 0x" + hex(command) + ": " + last_error + " after " +
                                                 std::to_string(kLmsRequestTries) + " tries");
  }

  static std::string hex(uint8_t b) {
    char s[4];
    std::snprintf(s, sizeof s, "%02X", b);
    return s;
  }

  Status switch_mode(std::vector<uint8_t> data, Duration timeout) {
    const uint8_t mode = data.at(0);
    auto r = request(kCmdSwitchMode, data, kReplySwitchMode, timeout);
    if (!r) return r.error();
    if (r->data.empty() || r->data[0] != 0x00) {
      return SessionError::make(port_->path(), "mode 0x" + hex(mode) + " refused (code " +
                                                   (r->data.empty() ? std::string("none") : hex(r->data[0])) + ")");
    }
    return Status::Ok();
  }

  // ---- session steps ----
  Result<int> detect_baud() {
    set_state("detecting baud rate", false);
    std::vector<int> candidates{options_.baud};
    for (int b : kSupportedBauds) {
      if (b != options_.baud) candidates.push_back(b);
    }
    for (int baud : candidates) {
      if (!running_.load()) break;
      if (auto s = port_->set_baud(baud); !s) return s.error();
      clear_input();
      saw_values_ = false;
      // A streaming scanner (or one that just powered on) shows itself without being asked.
      const uint64_t before = parser_.counters().telegrams;
      Time deadline = now() + kLmsProbeTimeout;
      while (running_.load() && now() < deadline) {
        if (auto s = pump(kReadSlice); !s) return s.error();
        if (parser_.counters().telegrams > before) return baud;
      }
      // Otherwise probe with the error/test request, as drivers in the field do. Only a telegram
      // with a good CRC counts: at a wrong rate the garbage holds 0x06 bytes that look like ACKs.
      const auto probe = encode_request(kCmdErrorTest, {});
      if (auto s = port_->write(probe.data(), probe.size()); !s) return s.error();
      deadline = now() + kLmsProbeTimeout;
      while (running_.load() && now() < deadline) {
        if (auto s = pump(kReadSlice); !s) return s.error();
        if (parser_.counters().telegrams > before) return baud;
      }
    }
    return SessionError::make(port_->path(), "no LMS200 answers at 9600, 19200, 38400 or 500000 baud");
  }

  Status configure(int current_baud) {
    set_state("configuring", false);
    // Stop a running stream first so replies are not buried in measured values.
    if (saw_values_) {
      if (auto s = switch_mode({kModeOnRequest}, kLmsModeSwitchTimeout); !s) return s;
      saw_values_ = false;  // the scanner stops streaming once its confirmation is out
    }
    if (current_baud != options_.baud) {
      if (auto s = switch_mode({*baud_mode_byte(options_.baud)}, kLmsModeSwitchTimeout); !s) return s;
      if (auto s = port_->set_baud(options_.baud); !s) return s;
      clear_input();
      if (auto r = request(kCmdErrorTest, {}, kReplyErrorTest, kLmsReplyTimeout); !r) {
        return r.error().with_context("after switching to " + std::to_string(options_.baud) + " baud");
      }
    }
    auto type = request(kCmdType, {}, kReplyType, kLmsReplyTimeout);
    if (!type) return type.error();
    type_ = std::string(type->data.begin(), type->data.end());
    auto status_reply = request(kCmdStatus, {}, kReplyStatus, kLmsReplyTimeout);
    if (!status_reply) return status_reply.error();
    auto status = decode_status(status_reply->data);
    if (!status) return SessionError::make(port_->path(), status.error().message);
    active_variant_ = status->variant;
    if (options_.configure && !(status->variant == variant_)) {
      auto r = request(kCmdVariant, encode_variant(variant_), kReplyVariant, kLmsModeSwitchTimeout);
      if (!r) return r.error();
      if (r->data.empty() || r->data[0] != 0x01) {
        return SessionError::make(port_->path(), "variant " + std::to_string(variant_.fov_deg) + " deg / " +
                                                     std::to_string(options_.resolution_deg) + " deg refused");
      }
      active_variant_ = variant_;
    }
    auto config = request(kCmdReadConfig, {}, kReplyReadConfig, kLmsReplyTimeout);
    if (!config) return config.error();
    std::vector<uint8_t> block = config->data;
    if (block.size() != kConfigBlockSize && block.size() != kConfigBlockSizeOld) {
      return SessionError::make(
          port_->path(), "configuration block of " + std::to_string(block.size()) + " bytes (expected 32 or 34)");
    }
    std::vector<uint8_t> wanted = block;
    if (options_.configure) {
      wanted[kConfigUnits] = options_.units == "cm" ? 0 : 1;
      if (options_.realtime_index) {
        wanted[kConfigAvailability] |= kAvailabilityRealTimeIndex;
      } else {
        wanted[kConfigAvailability] &= static_cast<uint8_t>(~kAvailabilityRealTimeIndex);
      }
    }
    if (wanted != block) {
      std::vector<uint8_t> login(9);
      login[0] = kModeInstallation;
      std::memcpy(&login[1], kDefaultPassword, 8);
      if (auto s = switch_mode(login, kLmsModeSwitchTimeout); !s) return s;
      auto w = request(kCmdWriteConfig, wanted, kReplyWriteConfig, kLmsConfigWriteTimeout);
      if (!w) return w.error();
      if (w->data.empty() || w->data[0] != 0x01) {
        return SessionError::make(port_->path(), "configuration (units, real-time index) refused");
      }
      block = wanted;
    }
    realtime_index_ = (block[kConfigAvailability] & kAvailabilityRealTimeIndex) != 0;
    return Status::Ok();
  }

  // Scanner turns between two scans the line can carry at this rate (1 when it keeps up).
  int expected_gap() const {
    const double bytes = 4 + 1 + 2 + 2.0 * active_variant_.beams() + (realtime_index_ ? 1 : 0) + 1 + 2;
    const double tx_s = bytes * 10.0 / baud_;
    const double period_s = active_variant_.turns_per_scan() / kMirrorHz;
    return std::max(1, static_cast<int>(std::ceil(tx_s / period_s - 0.5)));
  }

  void on_values(const Telegram& t, Time last_byte) {
    auto mv = decode_values(t.data, realtime_index_);
    if (!mv || mv->values.size() != static_cast<size_t>(active_variant_.beams()) || mv->partial) {
      std::lock_guard lock(mutex_);
      ++stats_.scans_lost;  // a valid telegram whose content does not fit is a scan we cannot use
      return;
    }
    uint64_t lost = 0;
    if (have_last_) {
      if (mv->scan_index && last_index_) {
        const int gap = (*mv->scan_index - *last_index_) & 0xFF;
        // When the line is the bottleneck (low rates) the scanner sends the newest scan once the line
        // is free, so the gap varies by one with the phase of replies; at 500 kbaud it is exact.
        const int allowed = expected_gap_ + (expected_gap_ > 1 ? 1 : 0);
        if (gap > allowed) lost = static_cast<uint64_t>(gap - allowed);
      } else {
        const double interval = expected_gap_ * active_variant_.turns_per_scan() / kMirrorHz;
        const double dt = to_seconds(last_byte - last_stamp_);
        if (dt > 1.5 * interval) lost = static_cast<uint64_t>(std::lround(dt / interval) - 1);
      }
    }
    have_last_ = true;
    last_index_ = mv->scan_index;
    last_stamp_ = last_byte;
    last_scan_at_ = now();

    Scan scan;
    scan.stamp = last_byte;
    scan.start_angle_rad = deg_to_rad(active_variant_.start_deg());
    scan.angle_step_rad = deg_to_rad(active_variant_.resolution_cdeg / 100.0);
    scan.range_m.resize(mv->values.size());
    scan.flags.resize(mv->values.size());
    const double scale = mv->units == Units::kMm ? 1e-3 : 1e-2;
    for (size_t i = 0; i < mv->values.size(); ++i) {
      const uint16_t v = mv->values[i];
      const uint16_t d = v & kDistanceMask;
      uint8_t flag = kBeamOk;
      if (d >= kFirstErrorCode) {
        flag = d == kCodeNoReturn ? kBeamNoReturn : d == kCodeDazzle ? kBeamDazzle : kBeamError;
      } else if (v & 0x8000) {
        flag = kBeamDazzle;  // bit 15 in the default measuring mode: dazzle
      }
      scan.flags[i] = flag;
      scan.range_m[i] = flag == kBeamOk ? static_cast<float>(d * scale) : 0.0f;
    }
    rate_window_.push_back(last_byte);
    while (!rate_window_.empty() && last_byte - rate_window_.front() > kRateWindow) rate_window_.pop_front();
    {
      std::lock_guard lock(mutex_);
      scan.sequence = stats_.scans++;
      stats_.scans_lost += lost;
      if (rate_window_.size() >= 2) {
        stats_.scan_rate_hz =
            static_cast<double>(rate_window_.size() - 1) / to_seconds(rate_window_.back() - rate_window_.front());
      }
    }
    if (callback_) callback_(scan);
  }

  Status stream() {
    if (auto s = switch_mode({kModeContinuous}, kLmsModeSwitchTimeout); !s) return s;
    streaming_ = true;
    expected_gap_ = expected_gap();
    have_last_ = false;
    last_scan_at_ = now();
    set_state("streaming", true);
    log().info("{}: {} streaming {} deg / {} deg at {} baud{}", port_->path(), type_, active_variant_.fov_deg,
               active_variant_.resolution_cdeg / 100.0, baud_, realtime_index_ ? " (scan index on)" : "");
    while (running_.load()) {
      if (auto s = pump(kReadSlice); !s) return s;
      if (now() - last_scan_at_ > kLmsStreamTimeout) {
        return SessionError::make(port_->path(),
                                  "no scans for " + std::to_string(to_seconds(kLmsStreamTimeout)) + " s");
      }
    }
    return Status::Ok();
  }

  Status session(const std::string& path) {
    auto port = SerialPort::open(path, options_.baud);
    if (!port) return port.error();
    port_ = std::move(*port);
    streaming_ = false;
    auto baud = detect_baud();
    if (!baud) return baud.error();
    baud_ = *baud;
    if (auto s = configure(*baud); !s) return s;
    baud_ = options_.baud;
    return stream();
  }

  Result<std::string> resolve_port() {
    if (!is_usb_spec(options_.port)) return options_.port;
    auto spec = parse_usb_spec(options_.port);
    if (!spec) return spec.error();
    auto tty = find_usb_tty(*spec, options_.sysfs_root);
    if (!tty) return tty.error();
    return tty->string();
  }

  void run() {
    if (is_usb_spec(options_.port)) {
      // Hot-plug cuts the back-off short after a replug; without libusb access the back-off alone
      // finds the adapter again.
      if (auto spec = parse_usb_spec(options_.port)) {
        auto w = UsbHotplugWatcher::create(*spec, [this](bool arrived) {
          if (arrived) plugged_in_ = true;
        });
        if (w) {
          watcher_ = std::move(*w);
        } else {
          log().info("LMS200: no USB hot-plug events ({}); polling by back-off", w.error().message);
        }
      }
    }
    double backoff_s = options_.backoff_initial_s;
    bool first = true;
    while (running_.load()) {
      if (!first) {
        std::lock_guard lock(mutex_);
        ++stats_.reconnects;
      }
      first = false;
      set_state("opening", false);
      const Time began = now();
      Status result;
      auto path = resolve_port();
      if (!path) {
        result = path.error();
        set_state("waiting for port", false);
      } else {
        result = session(*path);
      }
      // A session that streamed makes the next failure news again, even for the same reason.
      if (streaming_) last_reason_.clear();
      streaming_ = false;
      port_.reset();
      retire_parser();
      if (!running_.load()) break;
      if (now() - began >= kHealthySession && stats().scans > 0) backoff_s = options_.backoff_initial_s;
      // Once per change of reason, then a reminder at most every kReminder: an unattended exhibit
      // with its scanner unplugged keeps a readable log (the runtime's HUD shows the state).
      const std::string reason = result ? "session ended" : result.error().message;
      ++same_reason_count_;
      if (reason != last_reason_) {
        log().warn("LMS200: {}; reconnecting in {:.1f} s", reason, backoff_s);
        last_reason_ = reason;
        same_reason_count_ = 0;
        last_reason_logged_ = now();
      } else if (now() - last_reason_logged_ >= kReminder) {
        log().warn("LMS200: still {} ({} attempts since the last report; retrying every {:.1f} s)", reason,
                   same_reason_count_, backoff_s);
        same_reason_count_ = 0;
        last_reason_logged_ = now();
      } else {
        log().debug("LMS200: {}; reconnecting in {:.1f} s", reason, backoff_s);
      }
      {
        std::lock_guard lock(mutex_);
        stats_.connected = false;
        stats_.state = "reconnecting (" + reason + ")";  // the reason shows on the HUD
      }
      sleep_interruptible(from_seconds(backoff_s));
      backoff_s = std::min(options_.backoff_max_s, backoff_s * 2);
    }
  }

  Lms200Options options_;
  Variant variant_;
  Callback callback_;
  std::atomic<bool> running_{false};
  std::thread thread_;
  mutable std::mutex mutex_;
  ScanStats stats_;

  // Driver-thread state.
  static constexpr Duration kReminder = std::chrono::minutes(5);
  std::string last_reason_;  // why the last session ended, as logged
  uint64_t same_reason_count_ = 0;
  Time last_reason_logged_{};
  std::unique_ptr<SerialPort> port_;
  StreamParser parser_{true};
  StreamParser::Counters base_;
  std::deque<Telegram> inbox_;
  int acks_ = 0, naks_ = 0;
  bool saw_values_ = false;
  bool streaming_ = false;
  bool realtime_index_ = false;
  int baud_ = 9600;
  int expected_gap_ = 1;
  Variant active_variant_;
  std::string type_;
  bool have_last_ = false;
  std::optional<uint8_t> last_index_;
  Time last_stamp_{};
  Time last_scan_at_{};
  std::deque<Time> rate_window_;
  std::atomic<bool> plugged_in_{false};
  std::unique_ptr<UsbHotplugWatcher> watcher_;
};

}  // namespace

void parse_lms200_options(JsonObject& section, Lms200Options& out) {
  section.get("port", out.port);
  std::string usb;
  if (section.get("usb", usb)) {
    if (auto spec = parse_usb_spec(usb); !spec) {
      section.error("usb", spec.error().message);
    } else {
      out.port = starts_with(usb, "usb:") ? usb : "usb:" + usb;
    }
  }
  if (section.get("baud", out.baud) && !baud_mode_byte(out.baud)) {
    section.error("baud", "expected 9600, 19200, 38400 or 500000, got " + std::to_string(out.baud));
  }
  if (section.get("fov_deg", out.fov_deg) && out.fov_deg != 100 && out.fov_deg != 180) {
    section.error("fov_deg", "expected 100 or 180, got " + std::to_string(out.fov_deg));
  }
  if (section.get("resolution_deg", out.resolution_deg)) {
    const double r = out.resolution_deg;
    if (r != 0.25 && r != 0.5 && r != 1.0) {
      section.error("resolution_deg", "expected 0.25, 0.5 or 1, got " + std::to_string(r));
    } else if (r == 0.25 && out.fov_deg != 100) {
      section.error("resolution_deg", "0.25 deg needs fov_deg 100");
    }
  }
  section.get_enum("units", out.units, {"mm", "cm"});
  section.get("realtime_index", out.realtime_index);
  section.get("configure", out.configure);
  section.get("backoff_initial_s", out.backoff_initial_s, false, 0.01, 60.0);
  section.get("backoff_max_s", out.backoff_max_s, false, 0.01, 600.0);
}

Status validate_lms200_options(const Lms200Options& o) {
  const std::string where = "LMS200 options: ";
  if (o.port.empty()) return Error(where + "port: empty");
  if (is_usb_spec(o.port)) {
    if (auto spec = parse_usb_spec(o.port); !spec) return Error(where + "port: " + spec.error().message);
  }
  if (!baud_mode_byte(o.baud)) return Error(where + "baud: " + std::to_string(o.baud) + " is not an LMS200 rate");
  Variant v{o.fov_deg, static_cast<int>(std::lround(o.resolution_deg * 100))};
  if (!v.valid() || std::abs(o.resolution_deg * 100 - v.resolution_cdeg) > 1e-6) {
    return Error(where + "variant " + std::to_string(o.fov_deg) + " deg / " + std::to_string(o.resolution_deg) +
                 " deg is not an LMS200 variant");
  }
  if (o.units != "mm" && o.units != "cm") return Error(where + "units: \"" + o.units + "\" (mm or cm)");
  if (!(o.backoff_initial_s > 0) || o.backoff_max_s < o.backoff_initial_s) {
    return Error(where + "backoff: need 0 < backoff_initial_s <= backoff_max_s");
  }
  return Status::Ok();
}

std::unique_ptr<ScanSource> make_lms200_source(const Lms200Options& options) {
  return std::make_unique<Lms200Source>(options);
}

}  // namespace fog::touch
