// One cluster job (`mpirun -np N fogscreen run site.json --cluster`): N ranks, rank 0 the device
// rank (tracking, touch, the frame clock), every rank rendering its own outputs. ClusterSync keeps
// them on the same frame: a start-up handshake, the per-frame state broadcast from rank 0, the
// barrier before swap, and the agreement on scene switches — each with a deadline, so that a rank
// that hangs is detected by the others, and a liveness connection to every rank, so that a rank
// whose process ends is known at once (docs/cluster.md). No <mpi.h> here.
//
// Threads: one ClusterSync per process, used from one thread (the frame loop), plus the liveness
// watcher, which makes no MPI call; MPI is initialised with MPI_THREAD_FUNNELED. Every call is
// collective: every rank makes the same calls in the same order, once per frame.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "fog/cluster/frame_state.hpp"
#include "fog/cluster/frame_sync.hpp"
#include "fog/core/result.hpp"
#include "fog/scenes/installation.hpp"

namespace fog::cluster {

struct ClusterOptions {
  // A broadcast, barrier or agreement that does not complete within this: a rank is lost. With the
  // roll call, a hung rank ends the job within frame_timeout_s + roll_call_s (< 2 s); a dead one
  // is known sooner, through its liveness connection.
  double frame_timeout_s = 1.5;
  // How long the start-up handshake waits for ranks that start late (loading a big scene, a slow
  // machine); rank 0 logs every `startup_log_every_s` which ranks it still waits for.
  double startup_timeout_s = 60.0;
  double startup_log_every_s = 2.0;
  // After a timeout, how long the survivors exchange "alive" messages to name the lost rank(s).
  double roll_call_s = 0.3;                      // long enough for the survivors' deadlines to overlap
  size_t max_state_bytes = kMaxFrameStateBytes;  // larger broadcasts are refused
  // After start-up every two ranks hold a TCP connection (fog/cluster/liveness.hpp): a rank whose
  // process ends is known to the others at once, not after frame_timeout_s. Ranks that cannot
  // connect within liveness_connect_s (a firewall) fall back to the deadline, with a warning.
  bool liveness = true;
  double liveness_connect_s = 5.0;
};

// Why a call failed: kRankLost for a timeout, an MPI error, or a stop signal while a rank is
// missing (exit with kExitRankLost); kBadState for a state that does not encode/decode (a bug or
// corruption; also exit kExitRankLost); kStopped for a stop signal with every rank alive (the
// service manager stopping the job: exit 0).
enum class SyncFailure { kNone, kRankLost, kBadState, kStopped };

class ClusterSync final : public FrameSync {
 public:
  // Initialises MPI (MPI_Init_thread, unless already initialised; then finalised by the
  // destructor) and works on a duplicate of MPI_COMM_WORLD with MPI_ERRORS_RETURN.
  static Result<std::unique_ptr<ClusterSync>> init(int* argc, char*** argv, const ClusterOptions& options = {});
  // Works on a duplicate of an existing communicator, given as its Fortran handle
  // (MPI_Comm_c2f(comm)); MPI stays the caller's to finalise.
  static Result<std::unique_ptr<ClusterSync>> from_communicator(int fortran_comm, const ClusterOptions& options = {});
  ~ClusterSync() override;
  ClusterSync(const ClusterSync&) = delete;
  ClusterSync& operator=(const ClusterSync&) = delete;

  int rank() const override;
  int size() const override;
  const ClusterOptions& options() const;

  // Start-up handshake: every rank reports in (with its host name and pid, logged by rank 0), rank
  // 0 waits up to startup_timeout_s for all and logs "waiting for rank(s) ..." while it waits, then
  // releases everyone; then the liveness connections (ClusterOptions::liveness). An error names the
  // ranks that never came.
  Status startup();
  // Rank 0's `state` is sent to every rank and replaces theirs (rank 0's stays as it is).
  // `timeout_s`: this call's deadline instead of frame_timeout_s (e.g. the frame after a scene
  // switch, when every rank uploads the new scene before it gets here).
  Status broadcast(FrameState& state, std::optional<double> timeout_s = std::nullopt) override;
  // Returns once every rank has called it for this frame: the last step before swapping buffers.
  Status barrier_before_swap(std::optional<double> timeout_s = std::nullopt) override;
  // Every rank gives the newest scene-load generation it has finished loading; every rank gets
  // the smallest of them. The same answer on every rank in the same frame, so all switch together
  // once it reaches the generation asked for.
  Result<uint32_t> all_loaded(uint32_t my_loaded_generation) override;

  // Async-signal-safe: the app's stop-signal handler calls it (SIGTERM/SIGINT, and SIGUSR2, which
  // fogscreen-mpirun sends for a stop because mpirun forwards it without aborting the job). The
  // call in progress (or the next) stops waiting and holds the roll call: every rank alive ->
  // kStopped; ranks missing -> kRankLost naming them.
  static void notify_stop_signal();

  // After an error: which kind, and the ranks found lost (by the roll call; may be empty when the
  // MPI library gave the error itself). Every later call fails at once with the same error.
  SyncFailure failure() const;
  bool stopped() const override { return failure() == SyncFailure::kStopped; }
  const std::vector<int>& lost_ranks() const;
  // Frame-sync timings of the last calls (seconds), for the HUD and the bench.
  double last_broadcast_s() const;
  double last_barrier_s() const;

 private:
  struct Impl;
  explicit ClusterSync(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// The ClusterOptions of an installation's `cluster` section (frame_timeout_s, startup_timeout_s).
ClusterOptions cluster_options(const scenes::ClusterConfig& config);

}  // namespace fog::cluster
