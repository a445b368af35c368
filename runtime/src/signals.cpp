#include "fog/runtime/signals.hpp"

#include <atomic>
#include <csignal>

namespace fog::runtime {
namespace {
std::atomic<bool> g_stop{false};
std::atomic<uint32_t> g_reloads{0};
std::atomic<void (*)()> g_stop_hook{nullptr};
static_assert(std::atomic<uint32_t>::is_always_lock_free);
static_assert(std::atomic<void (*)()>::is_always_lock_free);
void on_stop_signal(int) {
  g_stop = true;
  if (auto hook = g_stop_hook.load()) hook();
}
void on_reload_signal(int) { g_reloads.fetch_add(1); }
}  // namespace

void install_runtime_signals() {
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  sigaction(SIGUSR2, &sa, nullptr);  // fogscreen-mpirun's stop: mpirun forwards it without aborting
  sa.sa_handler = on_reload_signal;
  sigaction(SIGHUP, &sa, nullptr);
}
void set_stop_signal_hook(void (*hook)()) { g_stop_hook = hook; }
bool stop_requested() { return g_stop.load(); }
void request_stop() { g_stop = true; }
void clear_stop_request() { g_stop = false; }
uint32_t take_reload_requests() { return g_reloads.exchange(0); }
void request_reload() { g_reloads.fetch_add(1); }

}  // namespace fog::runtime
