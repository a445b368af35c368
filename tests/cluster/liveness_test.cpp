// The liveness mesh of a cluster job (cluster/liveness.hpp), in one process over loopback: every
// two ranks connect; a rank that goes away without leave() is reported dead by every other at once,
// one that leaves is not, one that ends the job is "failed", not dead; strangers on the port (garbage, another job's
// hello, silence) are closed and ignored, and an unreachable rank is returned, not waited for forever.
#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <future>
#include <thread>

#include "fog/cluster/liveness.hpp"

namespace fog::cluster {
namespace {

using namespace std::chrono_literals;

std::string host() {
  char name[256]{};
  gethostname(name, sizeof name - 1);
  return name;
}

// `size` ranks, each listening; then connect_all on every rank at once (one thread each).
struct Mesh {
  std::vector<std::unique_ptr<Liveness>> ranks;
  std::vector<std::vector<int>> missing;

  explicit Mesh(int size, double timeout_s = 5.0, const std::vector<int>& absent = {}) {
    std::vector<PeerAddress> peers;
    for (int r = 0; r < size; ++r) {
      auto l = Liveness::listen(r, size);
      EXPECT_TRUE(l.ok()) << l.error().message;
      peers.push_back({host(), (*l)->port(), (*l)->token()});
      ranks.push_back(std::move(*l));
    }
    std::vector<std::future<std::vector<int>>> done;
    for (int r = 0; r < size; ++r) {
      if (std::find(absent.begin(), absent.end(), r) != absent.end()) {
        done.push_back(std::async(std::launch::deferred, [] { return std::vector<int>{}; }));
        continue;
      }
      done.push_back(
          std::async(std::launch::async, [&, r] { return ranks[size_t(r)]->connect_all(peers, timeout_s); }));
    }
    for (auto& d : done) missing.push_back(d.get());
  }
};

// Waits (bounded) for a condition set by the watcher thread.
template <class F>
bool eventually(F f) {
  for (int i = 0; i < 500; ++i) {
    if (f()) return true;
    std::this_thread::sleep_for(10ms);
  }
  return f();
}

TEST(Liveness, EveryTwoRanksConnectAndNobodyIsDead) {
  Mesh m(4);
  for (int r = 0; r < 4; ++r) {
    EXPECT_TRUE(m.missing[size_t(r)].empty()) << "rank " << r;
    for (int q = 0; q < 4; ++q) EXPECT_EQ(m.ranks[size_t(r)]->watched(q), q != r) << r << " watches " << q;
    EXPECT_FALSE(m.ranks[size_t(r)]->any_dead());
    EXPECT_FALSE(m.ranks[size_t(r)]->any_left());
  }
}

TEST(Liveness, ARankThatGoesAwayIsDeadForEveryOther) {
  Mesh m(3);
  m.ranks[1].reset();  // its sockets close, as when the process dies
  for (int r : {0, 2}) {
    ASSERT_TRUE(eventually([&] { return m.ranks[size_t(r)]->any_dead(); })) << "rank " << r;
    EXPECT_EQ(m.ranks[size_t(r)]->dead(), std::vector<int>{1});
    EXPECT_FALSE(m.ranks[size_t(r)]->left(1));
  }
}

TEST(Liveness, ARankThatLeavesIsNotDead) {
  Mesh m(3);
  m.ranks[2]->leave();
  m.ranks[2].reset();
  for (int r : {0, 1}) {
    ASSERT_TRUE(eventually([&] { return m.ranks[size_t(r)]->left(2); })) << "rank " << r;
    std::this_thread::sleep_for(50ms);  // the close that follows the leave byte
    EXPECT_FALSE(m.ranks[size_t(r)]->any_dead()) << "rank " << r;
    EXPECT_TRUE(m.ranks[size_t(r)]->any_left());
  }
}

TEST(Liveness, ARankThatEndsTheJobIsNotDeadButFailed) {
  // A survivor that lost a rank tells the others before it exits: they end too, and name the
  // dead rank alone.
  Mesh m(3);
  m.ranks[0].reset();      // rank 0 dies
  m.ranks[1]->fail_job();  // rank 1 finds out and ends the job
  m.ranks[1]->leave();     // (sends nothing more)
  m.ranks[1].reset();
  ASSERT_TRUE(eventually([&] { return m.ranks[2]->any_failed() && m.ranks[2]->dead().size() == 1; }));
  std::this_thread::sleep_for(50ms);
  EXPECT_EQ(m.ranks[2]->dead(), std::vector<int>{0});
  EXPECT_EQ(m.ranks[2]->failed(), std::vector<int>{1});
  EXPECT_FALSE(m.ranks[2]->left(1));
}

int connect_loopback(uint16_t port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(port);
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  EXPECT_EQ(::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a), 0) << std::strerror(errno);
  return fd;
}

TEST(Liveness, StrangersOnThePortAreClosedAndTheRealPeerStillConnects) {
  auto r0 = Liveness::listen(0, 2);
  auto r1 = Liveness::listen(1, 2);
  ASSERT_TRUE(r0.ok() && r1.ok());
  // Before rank 1 connects: garbage, another job's hello (size 5), a wrong token, and a silent
  // connection.
  const int garbage = connect_loopback((*r0)->port());
  ASSERT_EQ(::send(garbage, "GET / HTTP/1.0\r\n\r\n", 18, MSG_NOSIGNAL), 18);
  const int other_job = connect_loopback((*r0)->port());
  const uint8_t hello[20] = {'F', 'O', 'G', 'L', 1, 0, 0, 0, 5, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0};
  ASSERT_EQ(::send(other_job, hello, sizeof hello, MSG_NOSIGNAL), ssize_t(sizeof hello));
  const int silent = connect_loopback((*r0)->port());
  // Rank 1's own hello with a wrong token (a stranger who knows the job but not the run).
  const int wrong_token = connect_loopback((*r0)->port());
  uint8_t spoof[20] = {'F', 'O', 'G', 'L', 1, 0, 0, 0, 2, 0, 0, 0};
  const uint64_t not_it = (*r0)->token() ^ 1u;
  std::memcpy(spoof + 12, &not_it, 8);  // little-endian here, as the hello is
  ASSERT_EQ(::send(wrong_token, spoof, sizeof spoof, MSG_NOSIGNAL), ssize_t(sizeof spoof));
  const std::vector<PeerAddress> peers = {{host(), (*r0)->port(), (*r0)->token()},
                                          {host(), (*r1)->port(), (*r1)->token()}};
  auto accepting = std::async(std::launch::async, [&] { return (*r0)->connect_all(peers, 5.0); });
  std::this_thread::sleep_for(100ms);
  EXPECT_TRUE((*r1)->connect_all(peers, 5.0).empty());
  EXPECT_TRUE(accepting.get().empty());
  EXPECT_TRUE((*r0)->watched(1));
  EXPECT_FALSE((*r0)->any_dead());
  for (int fd : {garbage, other_job, wrong_token, silent}) ::close(fd);
  // Closing the strangers is not a death of rank 1.
  std::this_thread::sleep_for(50ms);
  EXPECT_FALSE((*r0)->any_dead());
}

TEST(Liveness, AnUnreachableRankIsReturnedWithinTheTimeout) {
  // Rank 2 never calls connect_all (and then goes away): ranks 0 and 1 connect to each other and
  // give up on rank 2 after the timeout.
  Mesh m(3, 0.5, {2});  // (a hang would end in the test's timeout)
  EXPECT_EQ(m.missing[0], std::vector<int>{2});
  EXPECT_EQ(m.missing[1], std::vector<int>{2});
  EXPECT_TRUE(m.ranks[0]->watched(1));
}

TEST(Liveness, ARankOutsideTheJobIsAnError) {
  EXPECT_FALSE(Liveness::listen(3, 3).ok());
  EXPECT_FALSE(Liveness::listen(-1, 3).ok());
}

}  // namespace
}  // namespace fog::cluster
