#include "cluster_mode.hpp"

#include <cstdio>
#include <cstdlib>

#include "fog/cluster/recording.hpp"
#include "fog/core/log.hpp"
#include "fog/runtime/signals.hpp"
#if defined(FOG_WITH_MPI)
#include "fog/cluster/cluster_sync.hpp"
#endif

namespace fog::app {

namespace {
#if defined(FOG_WITH_MPI)
Status add_recorder(ClusterRole& role, const std::filesystem::path& record_file) {
  role.sync = role.transport.get();
  if (record_file.empty()) return {};
  auto rec = cluster::RecordingSync::open(*role.transport, record_file);
  if (!rec) return rec.error();
  if (role.device_rank()) log().info("cluster: recording rank 0's frame states to {}", record_file.string());
  role.recorder = std::move(*rec);
  role.sync = role.recorder.get();
  return {};
}
#endif
}  // namespace

bool cluster_supported() {
#if defined(FOG_WITH_MPI)
  return true;
#else
  return false;
#endif
}

Result<ClusterRole> join_cluster(const scenes::Installation& inst, const std::filesystem::path& record_file,
                                 double frame_timeout_s) {
#if defined(FOG_WITH_MPI)
  auto options = cluster::cluster_options(inst.cluster);
  if (frame_timeout_s > 0) options.frame_timeout_s = frame_timeout_s;
  auto sync = cluster::ClusterSync::init(nullptr, nullptr, options);
  if (!sync) return sync.error();
  ClusterRole role;
  role.rank = (*sync)->rank();
  role.size = (*sync)->size();
  // The stop signal also stops the collective call in progress (it may wait for a dead rank).
  runtime::set_stop_signal_hook(&cluster::ClusterSync::notify_stop_signal);
  role.transport = std::move(*sync);
  auto mine = scenes::outputs_of_rank(inst, role.rank, role.size);
  if (!mine) return mine.error();
  role.outputs = *mine;
  role.installation = scenes::installation_with_outputs(inst, role.outputs);
  std::string names;
  for (const auto& o : role.installation.outputs) names += (names.empty() ? "" : ", ") + o.name;
  log().info("cluster: rank {} of {}{}: outputs {}", role.rank, role.size, role.device_rank() ? " (devices)" : "",
             names.empty() ? std::string("none") : names);
  if (role.installation.outputs.empty())
    return Error(inst.file.string() + ": cluster: rank " + std::to_string(role.rank) + " has no output to render");
  if (Status s = add_recorder(role, record_file); !s) return s.error();
  return role;
#else
  (void)inst;
  (void)record_file;
  (void)frame_timeout_s;
  return Error(
      "--cluster: this build of fogscreen has no MPI (built with FOG_WITH_MPI off; install libopenmpi-dev "
      "openmpi-bin and rebuild)");
#endif
}

Result<ClusterRole> replay_cluster(const scenes::Installation& inst, const std::filesystem::path& file) {
  auto replay = cluster::ReplaySync::open(file);
  if (!replay) return replay.error();
  ClusterRole role;
  role.rank = 1;  // a follower: plans, touches and poses come from the file
  role.size = 1;
  role.transport = std::move(*replay);
  role.sync = role.transport.get();
  role.installation = inst;
  log().info("replay: frame states from {}, every output", file.string());
  return role;
}

std::optional<int> start_exhibit(runtime::Runtime& rt, ClusterRole* role, const char* who) {
  Status s = rt.load_first_scene();
#if defined(FOG_WITH_MPI)
  if (s && role) {
    if (auto* mpi = dynamic_cast<cluster::ClusterSync*>(role->transport.get())) s = mpi->startup();
  }
#endif
  if (s) return std::nullopt;
  log().error("{}: {}", who, s.error().message);
  if (!role) return 1;
  const int status = cluster_exit_status(*role, 1);
  exit_now_if_rank_lost(status);
  return status;
}

int cluster_exit_status(const ClusterRole& role, int rc) {
#if defined(FOG_WITH_MPI)
  if (auto* mpi = dynamic_cast<cluster::ClusterSync*>(role.transport.get())) {
    switch (mpi->failure()) {
      case cluster::SyncFailure::kNone:
        return rc;
      case cluster::SyncFailure::kStopped:
        return 0;
      case cluster::SyncFailure::kRankLost:
      case cluster::SyncFailure::kBadState:
        return cluster::kExitRankLost;
    }
  }
#else
  (void)role;
#endif
  return rc;
}

void exit_now_if_rank_lost(int status) {
  if (status != cluster::kExitRankLost) return;
  log().info("cluster: exiting with status {} so that the service manager restarts the job", status);
  log().flush();
  std::fflush(stdout);
  std::fflush(stderr);
  std::_Exit(status);
}

}  // namespace fog::app
