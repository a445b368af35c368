// Liveness: a TCP connection between every two ranks of a cluster job, watched by one thread per
// rank. The kernel closes a process's sockets when it dies (crash, SIGKILL, the OOM killer), on
// any machine, so every other rank knows within milliseconds which rank is gone — without waiting
// for a frame deadline and without depending on what the MPI launcher does. What it cannot see (a
// hung rank, a machine that loses power, a pulled cable: no FIN is sent) the frame deadline finds.
// A rank that ends on purpose says so first (leave()), so that its closing is not taken for death.
//
// Threads: listen(), connect_all() and leave() from the owner's thread; dead(), any_dead(),
// watched() from any thread. The watcher thread makes no MPI call (MPI_THREAD_FUNNELED stays true).
// Failure: listen() fails only when no socket can be opened; connect_all() never fails the job — it
// returns the ranks it could not reach within the timeout (a firewall between machines, a host name
// that does not resolve), which are then watched by the frame deadline alone.
// Hostile input: a connection that does not send a peer rank's 20-byte hello, with this rank's
// random token, within a second, or sends a wrong one (another job, a port scanner), is closed and
// ignored. The port listens only until every peer has connected (start-up).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "fog/core/result.hpp"

namespace fog::cluster {

struct PeerAddress {
  std::string host;    // the rank's host name (gethostname); this host's own name: loopback
  uint16_t port = 0;   // its liveness port (Liveness::port())
  uint64_t token = 0;  // its token (Liveness::token()): a hello without it is refused
};

class Liveness {
 public:
  // Listens on an ephemeral TCP port of every interface (IPv6 dual-stack, else IPv4).
  static Result<std::unique_ptr<Liveness>> listen(int rank, int size);
  // Closes every connection (a peer takes that for a death unless leave() came first) and joins
  // the watcher.
  ~Liveness();
  Liveness(const Liveness&) = delete;
  Liveness& operator=(const Liveness&) = delete;

  uint16_t port() const;
  // Random per run: a connecting rank must send it, so that only the job's own ranks (which
  // learn it through MPI) can connect.
  uint64_t token() const;
  // peers[r]: rank r's address (peers[rank] is this rank's own). Connects to every lower rank and
  // accepts every higher one, all within timeout_s, then starts watching. Returns the ranks this
  // rank is not connected to. Call once, on every rank at about the same time.
  std::vector<int> connect_all(const std::vector<PeerAddress>& peers, double timeout_s);

  bool any_dead() const;          // some watched rank's connection closed without leave()/fail_job()
  std::vector<int> dead() const;  // those ranks, ascending
  bool any_left() const;          // some watched rank called leave()
  bool left(int rank) const;
  bool any_failed() const;          // some watched rank called fail_job()
  std::vector<int> failed() const;  // those ranks, ascending
  bool watched(int rank) const;     // connected to `rank` (whether or not it died since)
  // Tells every peer that this rank ends on purpose (a clean stop or the end of the run). Once:
  // after leave() or fail_job() neither sends again.
  void leave();
  // Tells every peer that this rank ends the job because it lost a rank (or its sync failed), so
  // that they end at once too and do not count it among the dead.
  void fail_job();

 private:
  struct Impl;
  explicit Liveness(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace fog::cluster
