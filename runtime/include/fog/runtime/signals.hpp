// Process signals of a live exhibit: SIGINT/SIGTERM ask the frame loop to stop, and so does SIGUSR2
// (a cluster job's stop: cluster/fogscreen-mpirun turns SIGTERM into SIGUSR2 for mpirun, which
// forwards it to every rank instead of aborting the job); SIGHUP asks it to reload the scene. The handlers only set
// flags (async-signal-safe); the loop reads them once per frame. Process-wide state: one exhibit per process.
#pragma once

#include <cstdint>

namespace fog::runtime {

void install_runtime_signals();
// Also called from the stop-signal handler (so it must be async-signal-safe): a cluster job's
// ClusterSync::notify_stop_signal, which stops the collective call in progress. Null: none.
void set_stop_signal_hook(void (*hook)());
bool stop_requested();
void request_stop();
// SIGHUPs since the last call (0 = none). Several between two frames coalesce into one reload;
// the runtime logs how many were folded together.
uint32_t take_reload_requests();
// Tests: as if SIGHUP had arrived.
void request_reload();
// Tests: forget a stop request (a new run in the same process).
void clear_stop_request();

}  // namespace fog::runtime
