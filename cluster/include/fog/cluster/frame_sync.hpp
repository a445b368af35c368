// What the frame loop of a cluster job needs from its transport (docs/cluster.md): rank 0 (the
// device rank) hands every rank the frame state, every rank reports which scene load it has
// finished, and all meet before the swap. ClusterSync (MPI, cluster_sync.hpp) is the real one;
// tests hand the runtime their own. fog::cluster_state, no MPI here.
//
// Threads: the frame loop's only. Every call is collective: every rank makes the same calls in the
// same order. A failed call (a lost rank, a stop signal) fails every later one; the caller ends the
// job (ClusterSync::failure() says with which exit status).
#pragma once

#include <cstdint>
#include <optional>

#include "fog/cluster/frame_state.hpp"
#include "fog/core/result.hpp"

namespace fog::cluster {

// The exit status of a rank that ends because another rank was lost (died, hung, or the MPI
// library reported an error): EX_TEMPFAIL, "try again" — the service manager restarts the job
// (docs/cluster.md, docs/systemd). Distinct from every other exit code of `fogscreen` (docs/cli.md).
inline constexpr int kExitRankLost = 75;

class FrameSync {
 public:
  virtual ~FrameSync() = default;
  virtual int rank() const = 0;
  virtual int size() const = 0;
  bool is_device_rank() const { return rank() == 0; }
  // Rank 0's `state` replaces every other rank's. `timeout_s`: this call's deadline instead of
  // the job's frame timeout (the frame after a scene switch uploads the scene first).
  virtual Status broadcast(FrameState& state, std::optional<double> timeout_s) = 0;
  // Returns once every rank has called it for this frame.
  virtual Status barrier_before_swap(std::optional<double> timeout_s) = 0;
  // The smallest of every rank's `my_loaded_generation`: the same answer on every rank.
  virtual Result<uint32_t> all_loaded(uint32_t my_loaded_generation) = 0;
  // After a failed call: true when the job is being stopped with every rank alive (a stop signal,
  // or a rank that stopped first): the loop ends as for a stop request and the rank exits 0.
  virtual bool stopped() const { return false; }
};

}  // namespace fog::cluster
