// `run --cluster` and `demo --cluster` (docs/cluster.md): this process's part of an MPI job, and
// `run --record-states / --replay-states`. The app's glue only: the frame loop's side is
// fog::runtime (RuntimeOptions::sync), the MPI side fog::cluster.
#pragma once

#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "fog/cluster/frame_sync.hpp"
#include "fog/core/result.hpp"
#include "fog/runtime/runtime.hpp"
#include "fog/scenes/installation.hpp"

namespace fog::app {

// Whether this build can join an MPI job (FOG_WITH_MPI).
bool cluster_supported();

struct ClusterRole {
  std::unique_ptr<cluster::FrameSync> transport;  // ClusterSync (MPI) or ReplaySync
  std::unique_ptr<cluster::FrameSync> recorder;   // with --record-states: wraps the transport
  cluster::FrameSync* sync = nullptr;             // what the runtime uses: recorder or transport
  std::vector<size_t> outputs;                    // this rank's (indices into installation.outputs); empty: all
  scenes::Installation installation;              // what this rank presents
  int rank = 0, size = 1;
  bool device_rank() const { return rank == 0; }
};

// Joins the MPI job this process was started in (mpirun), finds its outputs from the site's
// `cluster` section, and with `record_file` records rank 0's frame states; `frame_timeout_s`
// (> 0) replaces the section's cluster.frame_timeout_s. An error when this build has no MPI
// (FOG_WITH_MPI off), MPI does not start, or the section does not fit the job.
Result<ClusterRole> join_cluster(const scenes::Installation& installation, const std::filesystem::path& record_file,
                                 double frame_timeout_s = 0);
// One process replaying a recording: every output, the states from the file.
Result<ClusterRole> replay_cluster(const scenes::Installation& installation, const std::filesystem::path& file);
// Loads the runtime's first scene and, in a job (`role` set), waits for every rank (the start-up
// handshake; no-op for a replay). nullopt when ready; else the error is logged (as `who`: "run",
// "demo") and this is the exit status to return (a lost rank: the process exits at once, 75).
std::optional<int> start_exhibit(runtime::Runtime& runtime, ClusterRole* role, const char* who);
// The exit status of a cluster rank whose loop ended with `rc` (0 or an error's 1): 75 when a rank
// was lost (docs/cli.md), 0 when the job was stopped by a signal with every rank alive, else rc.
int cluster_exit_status(const ClusterRole& role, int rc);
// With status 75 (a rank lost): flushes the log and ends the process at once, without the
// destructors (MPI's and the GL stack's may wait for the lost peer; mpirun kills what lingers).
// Any other status returns.
void exit_now_if_rank_lost(int status);

}  // namespace fog::app
