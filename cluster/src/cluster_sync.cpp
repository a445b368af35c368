#include "fog/cluster/cluster_sync.hpp"

#include <mpi.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cstring>
#include <thread>

#include <fmt/format.h>

#include "fog/cluster/liveness.hpp"
#include "fog/core/log.hpp"

namespace fog::cluster {
namespace {

using Clock = std::chrono::steady_clock;

// The first broadcast carries [u32 length][payload] in this many bytes; a longer state needs a
// second broadcast of the rest (real frames are a few hundred bytes).
constexpr int kInlineBytes = 4096;
constexpr int kTagHello = 9101;
constexpr int kTagRelease = 9102;
constexpr int kTagRollCall = 9103;
constexpr int kHostBytes = 64;
// Wait results besides 0 (done) and MPI error codes.
constexpr int kWaitTimeout = 1, kWaitStopSignal = 2, kWaitPeerDied = 3;
constexpr double kLeftGrace_s = 0.25;

struct Hello {
  int32_t rank = 0;
  int32_t pid = 0;
  char host[kHostBytes]{};
};

std::string mpi_error_text(int code) {
  char text[MPI_MAX_ERROR_STRING]{};
  int n = 0;
  MPI_Error_string(code, text, &n);
  return std::string(text, size_t(std::max(n, 0)));
}

double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

std::atomic<bool> g_stop_signal{false};
static_assert(std::atomic<bool>::is_always_lock_free, "set from a signal handler");

std::string rank_list(const std::vector<int>& ranks) {
  std::string s;
  for (int r : ranks) s += (s.empty() ? "" : ", ") + std::to_string(r);
  return s;
}

}  // namespace

struct ClusterSync::Impl {
  ClusterOptions options;
  MPI_Comm comm = MPI_COMM_NULL;
  bool finalize = false;  // this object initialised MPI
  int rank = 0, size = 1;
  uint64_t calls = 0;  // collective calls so far (for messages)
  SyncFailure failure = SyncFailure::kNone;
  std::optional<Error> error;
  std::vector<int> lost;
  double last_broadcast_s = 0, last_barrier_s = 0;
  std::vector<uint8_t> inline_buffer = std::vector<uint8_t>(kInlineBytes);
  std::unique_ptr<Liveness> liveness;  // after startup(), when options.liveness

  Status fail(SyncFailure kind, const std::string& message) {
    failure = kind;
    error = Error("cluster: rank " + std::to_string(rank) + ": " + message);
    if (kind == SyncFailure::kStopped) {
      log().info("{}", error->message);  // the job was stopped: not an error
    } else {
      log().error("{}", error->message);
      if (liveness) liveness->fail_job();  // the others end at once too, without waiting for a deadline
    }
    return *error;
  }

  // Polls `request` until it completes or `timeout_s` passes; spins briefly, then sleeps in short
  // steps so that ranks sharing a core (tests, --oversubscribe) leave it to the others.
  // Returns 0 on completion, kWaitTimeout, kWaitStopSignal (a stop signal, or a peer that left on
  // purpose: the job is stopping), kWaitPeerDied (a liveness connection closed), else the MPI
  // error code.
  int wait(MPI_Request& request, double timeout_s) {
    const auto start = Clock::now();
    const auto deadline = start + std::chrono::duration<double>(timeout_s);
    std::optional<Clock::time_point> peer_left_at;
    int spins = 0;
    for (;;) {
      int done = 0;
      const int rc = MPI_Test(&request, &done, MPI_STATUS_IGNORE);
      if (rc != MPI_SUCCESS) return rc >= kWaitTimeout && rc <= kWaitPeerDied ? MPI_ERR_OTHER : rc;
      if (done) return 0;
      if (liveness && (liveness->any_dead() || liveness->any_failed())) return kWaitPeerDied;
      if (g_stop_signal.load(std::memory_order_relaxed)) return kWaitStopSignal;
      // A peer that left after the last frame of a run had done its part of this call: what it
      // sent is on its way, so the call is given a moment to complete before it counts as a stop.
      if (liveness && liveness->any_left()) {
        if (!peer_left_at) peer_left_at = Clock::now();
        if (seconds_since(*peer_left_at) > kLeftGrace_s) return kWaitStopSignal;
      }
      const auto now = Clock::now();
      if (now >= deadline) return kWaitTimeout;
      if (++spins > 200) std::this_thread::sleep_for(std::chrono::microseconds(spins > 2000 ? 500 : 20));
    }
  }

  // After a timeout or a stop signal: every survivor tells every other rank it is alive and
  // listens; whoever is not heard from is lost. A rank whose liveness connection closed is lost at
  // once. After a timeout the others are given roll_call_s (a hung rank is alive but silent);
  // after a stop signal a rank that is still connected is given up to frame_timeout_s (it may be
  // drawing a frame before it sees the signal), one without a liveness connection roll_call_s.
  void roll_call(bool stop_signal) {
    std::vector<MPI_Request> sends, recvs;
    std::vector<int32_t> in(size_t(size), -1);
    int32_t me = rank;
    std::vector<int> peers;
    for (int r = 0; r < size; ++r) {
      if (r == rank) continue;
      peers.push_back(r);
      MPI_Request s = MPI_REQUEST_NULL, q = MPI_REQUEST_NULL;
      MPI_Isend(&me, 1, MPI_INT32_T, r, kTagRollCall, comm, &s);
      MPI_Irecv(&in[size_t(r)], 1, MPI_INT32_T, r, kTagRollCall, comm, &q);
      sends.push_back(s);
      recvs.push_back(q);
    }
    const auto start = Clock::now();
    std::vector<bool> heard(peers.size(), false);
    auto gone = [&](size_t i) {  // dead, or ended the job: not waited for
      if (!liveness) return false;
      const auto died = liveness->dead(), ended = liveness->failed();
      return std::find(died.begin(), died.end(), peers[i]) != died.end() ||
             std::find(ended.begin(), ended.end(), peers[i]) != ended.end();
    };
    auto left = [&](size_t i) { return liveness && liveness->left(peers[i]); };  // stopped on purpose
    auto patience_s = [&](size_t i) {
      return stop_signal && liveness && liveness->watched(peers[i])
                 ? std::max(options.roll_call_s, options.frame_timeout_s)
                 : options.roll_call_s;
    };
    for (;;) {
      bool waiting = false;
      for (size_t i = 0; i < recvs.size(); ++i) {
        if (heard[i]) continue;
        int done = 0;
        if ((MPI_Test(&recvs[i], &done, MPI_STATUS_IGNORE) == MPI_SUCCESS && done) || left(i)) heard[i] = true;
        waiting = waiting || (!heard[i] && !gone(i) && seconds_since(start) < patience_s(i));
      }
      if (!waiting) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    lost.clear();
    for (size_t i = 0; i < peers.size(); ++i) {
      if (!heard[i]) lost.push_back(peers[i]);
    }
    // The requests are left pending on purpose: the lost ranks never match them, and the job ends.
  }

  Status lost_in(const std::string& what, int rc, double timeout_s) {
    if (rc == kWaitPeerDied) {
      lost = liveness->dead();
      std::string why;
      if (!lost.empty())
        why = "lost rank(s) " + rank_list(lost) + " (the process ended: its liveness connection closed)";
      if (const auto ended = liveness->failed(); !ended.empty()) {
        why += (why.empty() ? "" : "; ") + std::string("rank(s) ") + rank_list(ended) +
               " ended the job (a rank lost there: see its log)";
      }
      return fail(SyncFailure::kRankLost, what + ": " + why);
    }
    if (rc == kWaitStopSignal) {
      std::string why = "stopped by a signal";
      if (!g_stop_signal.load()) {
        std::vector<int> gone;
        for (int r = 0; r < size; ++r) {
          if (liveness->left(r)) gone.push_back(r);
        }
        why = "stopped: rank(s) " + rank_list(gone) + " stopped first";
      }
      roll_call(true);
      if (lost.empty()) return fail(SyncFailure::kStopped, what + ": " + why + ", every rank alive");
      return fail(SyncFailure::kRankLost, what + ": " + why + " (mpirun aborting the job?): lost rank(s) " +
                                              rank_list(lost) + " (no answer to the roll call)");
    }
    if (rc == kWaitTimeout) {
      roll_call(false);
      std::string who = lost.empty() ? "no rank missed the roll call (a rank is stalled or the network dropped)"
                                     : "lost rank(s) " + rank_list(lost) + " (no answer to the roll call)";
      return fail(SyncFailure::kRankLost, fmt::format("{} did not complete within {:g} s: {}", what, timeout_s, who));
    }
    return fail(SyncFailure::kRankLost, what + ": MPI error: " + mpi_error_text(rc));
  }

  Status check() const { return error ? Status(*error) : Status(); }

  // The liveness mesh (fog/cluster/liveness.hpp), once every rank has started: each rank listens,
  // the addresses go round with one allgather, and every two ranks connect. A rank it cannot
  // reach is logged and left to the frame deadline; only an MPI failure fails the job.
  Status start_liveness() {
    if (!options.liveness || size < 2) return {};
    auto l = Liveness::listen(rank, size);
    if (!l) {
      log().warn("cluster: rank {}: {} (a dead rank is found by the frame deadline instead)", rank, l.error().message);
      return {};
    }
    struct Address {
      char host[kHostBytes]{};
      int32_t port = 0;
      uint64_t token = 0;
    } mine;
    gethostname(mine.host, kHostBytes - 1);
    mine.port = (*l)->port();
    mine.token = (*l)->token();
    std::vector<Address> all(static_cast<size_t>(size));
    MPI_Request q = MPI_REQUEST_NULL;
    int rc = MPI_Iallgather(&mine, int(sizeof mine), MPI_BYTE, all.data(), int(sizeof mine), MPI_BYTE, comm, &q);
    const double timeout_s = std::max(options.frame_timeout_s, options.liveness_connect_s);
    if (rc == MPI_SUCCESS) rc = wait(q, timeout_s);
    if (rc != 0) return lost_in("the liveness address exchange", rc, timeout_s);
    std::vector<PeerAddress> peers(static_cast<size_t>(size));
    for (int r = 0; r < size; ++r) {
      peers[size_t(r)].host = std::string(all[size_t(r)].host, strnlen(all[size_t(r)].host, kHostBytes));
      peers[size_t(r)].port = uint16_t(all[size_t(r)].port);
      peers[size_t(r)].token = all[size_t(r)].token;
    }
    const auto missing = (*l)->connect_all(peers, options.liveness_connect_s);
    liveness = std::move(*l);
    if (rank == 0 && missing.empty())
      log().info("cluster: liveness connections to every rank: a rank that dies is known at once");
    return {};
  }
};

ClusterOptions cluster_options(const scenes::ClusterConfig& config) {
  ClusterOptions o;
  o.frame_timeout_s = config.frame_timeout_s;
  o.startup_timeout_s = config.startup_timeout_s;
  o.liveness = config.liveness;
  return o;
}

ClusterSync::ClusterSync(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

ClusterSync::~ClusterSync() {
  // A clean end (the run's end, or a stop with every rank alive): the peers are told first, so
  // they do not take this rank's closing for a death, and MPI is finalised (mpirun counts a rank
  // that exits without MPI_Finalize as failed and aborts the job). After a failure a peer is gone:
  // finalising could block on it.
  const bool clean =
      impl_->failure == SyncFailure::kNone || (impl_->failure == SyncFailure::kStopped && impl_->lost.empty());
  if (!clean) return;
  if (impl_->liveness) impl_->liveness->leave();
  if (impl_->comm != MPI_COMM_NULL) MPI_Comm_free(&impl_->comm);
  if (impl_->finalize) MPI_Finalize();
}

Result<std::unique_ptr<ClusterSync>> ClusterSync::init(int* argc, char*** argv, const ClusterOptions& options) {
  int initialised = 0;
  MPI_Initialized(&initialised);
  bool finalize = false;
  if (!initialised) {
    int provided = 0;
    if (MPI_Init_thread(argc, argv, MPI_THREAD_FUNNELED, &provided) != MPI_SUCCESS) {
      return Error("cluster: MPI_Init_thread failed");
    }
    finalize = true;
  }
  auto impl = std::make_unique<Impl>();
  impl->options = options;
  impl->finalize = finalize;
  if (MPI_Comm_dup(MPI_COMM_WORLD, &impl->comm) != MPI_SUCCESS) return Error("cluster: MPI_Comm_dup failed");
  MPI_Comm_set_errhandler(impl->comm, MPI_ERRORS_RETURN);
  MPI_Comm_rank(impl->comm, &impl->rank);
  MPI_Comm_size(impl->comm, &impl->size);
  return std::unique_ptr<ClusterSync>(new ClusterSync(std::move(impl)));
}

Result<std::unique_ptr<ClusterSync>> ClusterSync::from_communicator(int fortran_comm, const ClusterOptions& options) {
  int initialised = 0;
  MPI_Initialized(&initialised);
  if (!initialised) return Error("cluster: from_communicator needs MPI initialised by the caller");
  MPI_Comm base = MPI_Comm_f2c(MPI_Fint(fortran_comm));
  if (base == MPI_COMM_NULL) return Error("cluster: the communicator handle is MPI_COMM_NULL");
  auto impl = std::make_unique<Impl>();
  impl->options = options;
  if (MPI_Comm_dup(base, &impl->comm) != MPI_SUCCESS) return Error("cluster: MPI_Comm_dup failed");
  MPI_Comm_set_errhandler(impl->comm, MPI_ERRORS_RETURN);
  MPI_Comm_rank(impl->comm, &impl->rank);
  MPI_Comm_size(impl->comm, &impl->size);
  return std::unique_ptr<ClusterSync>(new ClusterSync(std::move(impl)));
}

void ClusterSync::notify_stop_signal() { g_stop_signal.store(true, std::memory_order_relaxed); }

int ClusterSync::rank() const { return impl_->rank; }
int ClusterSync::size() const { return impl_->size; }
const ClusterOptions& ClusterSync::options() const { return impl_->options; }
SyncFailure ClusterSync::failure() const { return impl_->failure; }
const std::vector<int>& ClusterSync::lost_ranks() const { return impl_->lost; }
double ClusterSync::last_broadcast_s() const { return impl_->last_broadcast_s; }
double ClusterSync::last_barrier_s() const { return impl_->last_barrier_s; }

Status ClusterSync::startup() {
  auto& m = *impl_;
  if (auto s = m.check(); !s) return s;
  const auto start = Clock::now();
  const double timeout_s = m.options.startup_timeout_s;
  if (m.rank != 0) {
    Hello hello;
    hello.rank = m.rank;
    hello.pid = int32_t(getpid());
    gethostname(hello.host, kHostBytes - 1);
    MPI_Request send = MPI_REQUEST_NULL, release = MPI_REQUEST_NULL;
    int32_t go = 0;
    MPI_Isend(&hello, int(sizeof hello), MPI_BYTE, 0, kTagHello, m.comm, &send);
    MPI_Irecv(&go, 1, MPI_INT32_T, 0, kTagRelease, m.comm, &release);
    double next_log_s = m.options.startup_log_every_s;
    for (;;) {
      const double wait_s = std::min(next_log_s, timeout_s) - seconds_since(start);
      const int rc = m.wait(release, std::max(wait_s, 0.0));
      if (rc == 0) break;
      if (rc != kWaitTimeout) return m.lost_in("start-up", rc, timeout_s);
      if (seconds_since(start) >= timeout_s) {
        return m.fail(SyncFailure::kRankLost, "start-up: rank 0 (the device rank) did not release the job within " +
                                                  fmt::format("{:g}", timeout_s) + " s");
      }
      log().info("cluster: rank {}: reported in, waiting for rank 0 to release the job ({:.1f} s of {:.0f} s)", m.rank,
                 seconds_since(start), timeout_s);
      next_log_s += m.options.startup_log_every_s;
    }
    MPI_Wait(&send, MPI_STATUS_IGNORE);
    if (go != 1) return m.fail(SyncFailure::kRankLost, "start-up: rank 0 gave up waiting for another rank");
    return m.start_liveness();
  }
  std::vector<Hello> hellos(size_t(m.size));
  std::vector<MPI_Request> recvs(size_t(m.size), MPI_REQUEST_NULL);
  std::vector<bool> in(size_t(m.size), false);
  in[0] = true;
  for (int r = 1; r < m.size; ++r) {
    MPI_Irecv(&hellos[size_t(r)], int(sizeof(Hello)), MPI_BYTE, r, kTagHello, m.comm, &recvs[size_t(r)]);
  }
  double next_log_s = m.options.startup_log_every_s;
  std::vector<int> missing;
  for (;;) {
    missing.clear();
    for (int r = 1; r < m.size; ++r) {
      if (in[size_t(r)]) continue;
      int done = 0;
      const int rc = MPI_Test(&recvs[size_t(r)], &done, MPI_STATUS_IGNORE);
      if (rc != MPI_SUCCESS) return m.fail(SyncFailure::kRankLost, "start-up: MPI error: " + mpi_error_text(rc));
      if (done) {
        in[size_t(r)] = true;
        const Hello& h = hellos[size_t(r)];
        log().info("cluster: rank {} on {} (pid {}) reported in after {:.1f} s", r,
                   std::string(h.host, strnlen(h.host, kHostBytes)), h.pid, seconds_since(start));
      } else {
        missing.push_back(r);
      }
    }
    if (missing.empty()) break;
    if (g_stop_signal.load(std::memory_order_relaxed)) {
      m.lost = missing;
      return m.fail(SyncFailure::kStopped,
                    "start-up: stopped by a signal while waiting for rank(s) " + rank_list(missing));
    }
    const double t = seconds_since(start);
    if (t >= timeout_s) break;
    if (t >= next_log_s) {
      log().info("cluster: waiting for rank(s) {} to start ({:.1f} s of {:.0f} s)", rank_list(missing), t, timeout_s);
      next_log_s += m.options.startup_log_every_s;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  const int32_t go = missing.empty() ? 1 : 0;
  std::vector<MPI_Request> sends;
  for (int r = 1; r < m.size; ++r) {
    if (!in[size_t(r)]) continue;
    MPI_Request s = MPI_REQUEST_NULL;
    MPI_Isend(&go, 1, MPI_INT32_T, r, kTagRelease, m.comm, &s);
    sends.push_back(s);
  }
  for (auto& s : sends) {
    if (const int rc = m.wait(s, m.options.frame_timeout_s); rc != 0)
      return m.lost_in("start-up release", rc, m.options.frame_timeout_s);
  }
  if (!missing.empty()) {
    m.lost = missing;
    return m.fail(SyncFailure::kRankLost, "start-up: rank(s) " + rank_list(missing) + " did not start within " +
                                              fmt::format("{:g}", timeout_s) + " s");
  }
  log().info("cluster: all {} ranks started in {:.1f} s", m.size, seconds_since(start));
  return m.start_liveness();
}

Status ClusterSync::broadcast(FrameState& state, std::optional<double> timeout_s) {
  auto& m = *impl_;
  const double deadline_s = timeout_s.value_or(m.options.frame_timeout_s);
  if (auto s = m.check(); !s) return s;
  const auto start = Clock::now();
  ++m.calls;
  std::vector<uint8_t> encoded;
  uint32_t length = 0;
  if (m.rank == 0) {
    auto e = encode_frame_state(state, m.options.max_state_bytes);
    // A state that does not encode must still be broadcast (as length 0), or the others would
    // time out and blame a rank that is alive.
    if (e) encoded = std::move(*e);
    length = uint32_t(encoded.size());
    std::memcpy(m.inline_buffer.data(), &length, 4);
    std::memcpy(m.inline_buffer.data() + 4, encoded.data(), std::min<size_t>(encoded.size(), kInlineBytes - 4));
    if (!e) {
      MPI_Request q = MPI_REQUEST_NULL;
      MPI_Ibcast(m.inline_buffer.data(), kInlineBytes, MPI_BYTE, 0, m.comm, &q);
      m.wait(q, deadline_s);
      return m.fail(SyncFailure::kBadState, "frame " + std::to_string(state.frame) + ": " + e.error().message);
    }
  }
  MPI_Request q = MPI_REQUEST_NULL;
  int rc = MPI_Ibcast(m.inline_buffer.data(), kInlineBytes, MPI_BYTE, 0, m.comm, &q);
  if (rc == MPI_SUCCESS) rc = m.wait(q, deadline_s);
  const std::string what = "the frame-state broadcast from rank 0 (call " + std::to_string(m.calls) + ")";
  if (rc != 0) return m.lost_in(what, rc, deadline_s);
  if (m.rank != 0) std::memcpy(&length, m.inline_buffer.data(), 4);
  if (length == 0) return m.fail(SyncFailure::kBadState, "rank 0 sent an empty frame state (it failed to encode)");
  if (length > m.options.max_state_bytes) {
    return m.fail(SyncFailure::kBadState, "rank 0 announced a frame state of " + std::to_string(length) +
                                              " bytes, over the limit of " + std::to_string(m.options.max_state_bytes));
  }
  if (length > kInlineBytes - 4) {
    if (m.rank != 0) {
      encoded.resize(length);
      std::memcpy(encoded.data(), m.inline_buffer.data() + 4, kInlineBytes - 4);
    }
    rc = MPI_Ibcast(encoded.data() + (kInlineBytes - 4), int(length - (kInlineBytes - 4)), MPI_BYTE, 0, m.comm, &q);
    if (rc == MPI_SUCCESS) rc = m.wait(q, deadline_s);
    if (rc != 0) return m.lost_in(what, rc, deadline_s);
  }
  if (m.rank != 0) {
    std::span<const uint8_t> bytes = length > kInlineBytes - 4
                                         ? std::span<const uint8_t>(encoded)
                                         : std::span<const uint8_t>(m.inline_buffer.data() + 4, length);
    auto decoded = decode_frame_state(bytes, m.options.max_state_bytes);
    if (!decoded) return m.fail(SyncFailure::kBadState, decoded.error().message);
    state = std::move(*decoded);
  }
  m.last_broadcast_s = seconds_since(start);
  return {};
}

Status ClusterSync::barrier_before_swap(std::optional<double> timeout_s) {
  auto& m = *impl_;
  const double deadline_s = timeout_s.value_or(m.options.frame_timeout_s);
  if (auto s = m.check(); !s) return s;
  const auto start = Clock::now();
  ++m.calls;
  MPI_Request q = MPI_REQUEST_NULL;
  int rc = MPI_Ibarrier(m.comm, &q);
  if (rc == MPI_SUCCESS) rc = m.wait(q, deadline_s);
  if (rc != 0) return m.lost_in("the swap barrier (call " + std::to_string(m.calls) + ")", rc, deadline_s);
  m.last_barrier_s = seconds_since(start);
  return {};
}

Result<uint32_t> ClusterSync::all_loaded(uint32_t my_loaded_generation) {
  auto& m = *impl_;
  if (auto s = m.check(); !s) return s.error();
  ++m.calls;
  uint32_t mine = my_loaded_generation, least = 0;
  MPI_Request q = MPI_REQUEST_NULL;
  int rc = MPI_Iallreduce(&mine, &least, 1, MPI_UINT32_T, MPI_MIN, m.comm, &q);
  if (rc == MPI_SUCCESS) rc = m.wait(q, m.options.frame_timeout_s);
  if (rc != 0)
    return m.lost_in("the scene-load agreement (call " + std::to_string(m.calls) + ")", rc, m.options.frame_timeout_s)
        .error();
  return least;
}

}  // namespace fog::cluster
