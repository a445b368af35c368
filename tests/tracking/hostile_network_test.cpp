// Hostile peers of the network trackers (issue #20), through real loopback sockets: a VRPN server
// that goes silent, one of another major version, one that floods sender descriptions, and a
// flood of malformed opentrack datagrams (each reason logged once, with its count, not per packet).
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstring>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>
#include <spdlog/sinks/ostream_sink.h>

#include "fog/core/log.hpp"
#include "fog/tracking/opentrack.hpp"
#include "fog/tracking/vrpn.hpp"
#include "sample_collector.hpp"

namespace fog::tracking {
namespace {

using test::eventually;
using test::kWaitS;

// Captures what fog::log() writes while it lives.
class LogCapture {
 public:
  LogCapture() : sink_(std::make_shared<spdlog::sinks::ostream_sink_mt>(out_)) { log().sinks().push_back(sink_); }
  ~LogCapture() {
    auto& sinks = log().sinks();
    sinks.erase(std::remove(sinks.begin(), sinks.end(), sink_), sinks.end());
  }
  size_t count(const std::string& needle) {
    log().flush();
    const std::string text = out_.str();
    size_t n = 0;
    for (size_t at = text.find(needle); at != std::string::npos; at = text.find(needle, at + 1)) ++n;
    return n;
  }
  std::string text() {
    log().flush();
    return out_.str();
  }

 private:
  std::ostringstream out_;
  std::shared_ptr<spdlog::sinks::ostream_sink_mt> sink_;
};

TEST(VrpnHostile, TheIdleTimeoutFollowsTheExpectedRate) {
  VrpnClientOptions o;
  EXPECT_DOUBLE_EQ(vrpn_idle_timeout_s(o), 2.0);  // 60 Hz: 20 periods is 0.33 s, the floor wins
  o.expected_rate_hz = 1;
  EXPECT_DOUBLE_EQ(vrpn_idle_timeout_s(o), 20.0);
  o.idle_timeout_s = 0.5;
  EXPECT_DOUBLE_EQ(vrpn_idle_timeout_s(o), 0.5);
}

TEST(VrpnHostile, ASilentServerIsDroppedAndReconnected) {
  auto server = VrpnTestServer::start("Tracker0");
  ASSERT_TRUE(server);
  VrpnClientOptions o;
  o.port = (*server)->port();
  o.reconnect_interval_s = 0.05;
  o.idle_timeout_s = 0.3;
  auto source = make_vrpn_source(o);
  test::Collector c;
  ASSERT_TRUE(source->start(c.callback()));
  ASSERT_TRUE((*server)->wait_for_clients(1, kWaitS));
  // The server says nothing after the handshake: the client must give up on it and come back.
  ASSERT_TRUE((*server)->wait_for_clients(2, kWaitS));
  ASSERT_TRUE(eventually([&] { return source->stats().dropped_by_reason["idle-timeout"] >= 1; }));
  EXPECT_EQ(source->stats().rejected, 0u);
  source->stop();
}

TEST(VrpnHostile, AnotherMajorVersionIsReportedAsSuch) {
  VrpnStreamParser p;
  std::vector<uint8_t> cookie(kVrpnCookieBytes, 0);
  const char* other = "vrpn: ver. 08.01  0";
  std::memcpy(cookie.data(), other, std::strlen(other));
  auto st = p.feed(cookie);
  ASSERT_FALSE(st);
  EXPECT_EQ(p.broken_reason(), "version-mismatch");
  EXPECT_NE(st.error().message.find("speaks \"vrpn: ver. 08.01"), std::string::npos) << st.error().message;
  EXPECT_NE(st.error().message.find("major versions must match"), std::string::npos) << st.error().message;

  VrpnStreamParser q;
  std::vector<uint8_t> http(kVrpnCookieBytes, 'x');
  std::memcpy(http.data(), "HTTP/1.1 400 Bad", 16);
  ASSERT_FALSE(q.feed(http));
  EXPECT_EQ(q.broken_reason(), "bad-cookie");
}

// A server of another VRPN major version, through the real transport: one accept, its cookie, then
// it holds the connection.
TEST(VrpnHostile, AVersionMismatchFromARealServerIsCountedByName) {
  int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  ASSERT_GE(fd, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  ASSERT_EQ(::listen(fd, 4), 0);
  socklen_t len = sizeof addr;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len);
  std::thread server([fd] {
    int c = ::accept(fd, nullptr, nullptr);
    if (c < 0) return;
    std::vector<char> cookie(kVrpnCookieBytes, 0);
    std::memcpy(cookie.data(), "vrpn: ver. 06.00  0", 19);
    [[maybe_unused]] auto n = ::send(c, cookie.data(), cookie.size(), MSG_NOSIGNAL);
    char sink[256];
    while (::recv(c, sink, sizeof sink, 0) > 0) {
    }
    ::close(c);
  });
  LogCapture logs;
  VrpnClientOptions o;
  o.port = ntohs(addr.sin_port);
  o.reconnect_interval_s = 30;  // one attempt is enough here
  auto source = make_vrpn_source(o);
  ASSERT_TRUE(source->start({}));
  ASSERT_TRUE(eventually([&] { return source->stats().rejected_by_reason["version-mismatch"] == 1; }));
  EXPECT_EQ(source->stats().dropped_by_reason["version-mismatch"], 1u);
  EXPECT_EQ(logs.count("(version-mismatch)"), 2u) << logs.text();  // once as a reject, once as a drop
  EXPECT_NE(logs.text().find("vrpn: ver. 06.00"), std::string::npos) << logs.text();
  source->stop();
  server.join();
  ::close(fd);
}

TEST(VrpnHostile, TheDescriptionTablesAreBounded) {
  VrpnStreamParser p;
  ASSERT_TRUE(p.feed(encode_vrpn_cookie()));
  // Renaming the same id again and again is not growth.
  for (int i = 0; i < 1000; ++i) ASSERT_TRUE(p.feed(encode_vrpn_description(-1, 7, "name" + std::to_string(i))));
  EXPECT_EQ(p.senders().size(), 1u);
  Status st;
  size_t accepted = 0;
  for (int id = 0; id < 100000 && st; ++id) {
    st = p.feed(encode_vrpn_description(-1, 1000 + id, "sender" + std::to_string(id)));
    if (st) ++accepted;
  }
  ASSERT_FALSE(st);
  EXPECT_EQ(p.broken_reason(), "too-many-descriptions");
  EXPECT_EQ(p.senders().size(), kVrpnMaxDescriptions);
  EXPECT_EQ(accepted, kVrpnMaxDescriptions - 1);
  EXPECT_NE(st.error().message.find("more than 256 sender descriptions"), std::string::npos) << st.error().message;
}

TEST(VrpnHostile, ADescriptionFloodDropsTheConnection) {
  auto server = VrpnTestServer::start("Tracker0");
  ASSERT_TRUE(server);
  VrpnClientOptions o;
  o.port = (*server)->port();
  o.reconnect_interval_s = 0.05;
  auto source = make_vrpn_source(o);
  ASSERT_TRUE(source->start({}));
  ASSERT_TRUE((*server)->wait_for_clients(1, kWaitS));
  std::vector<uint8_t> flood;
  for (int id = 1; id <= 2000; ++id) {
    auto m = encode_vrpn_description(-2, id, "type" + std::to_string(id));
    flood.insert(flood.end(), m.begin(), m.end());
  }
  (void)(*server)->send_raw(flood);  // the client may hang up part-way: that is the point
  ASSERT_TRUE(eventually([&] { return source->stats().rejected_by_reason["too-many-descriptions"] == 1; }));
  ASSERT_TRUE((*server)->wait_for_clients(2, kWaitS));
  source->stop();
}

TEST(OpentrackHostile, EachRejectionReasonIsLoggedOnceWithItsCount) {
  LogCapture logs;
  auto source = make_opentrack_source("127.0.0.1", 0);
  test::Collector c;
  ASSERT_TRUE(source->start(c.callback()));
  auto sender = OpentrackSender::open("127.0.0.1", opentrack_bound_port(*source));
  ASSERT_TRUE(sender) << sender.error().message;
  std::vector<uint8_t> short_packet(40, 0);
  for (int i = 0; i < 200; ++i) ASSERT_TRUE((*sender)->send_raw(short_packet));
  for (int i = 0; i < 50; ++i) ASSERT_TRUE((*sender)->send({std::nan(""), 0, 0, 0, 0, 0}));
  ASSERT_TRUE((*sender)->send({10, 20, 150, 5, 0, 0}));
  ASSERT_EQ(c.wait_for(1).size(), 1u);
  ASSERT_TRUE(eventually([&] { return source->stats().rejected == 250; }));
  EXPECT_EQ(source->stats().rejected_by_reason["size"], 200u);
  EXPECT_EQ(describe_reason_counts(source->stats().rejected_by_reason), "size 200, not-finite 50");
  // 250 rejections, two reasons: two lines (the next ones would come after kRejectLogIntervalS).
  EXPECT_EQ(logs.count("input rejected ("), 2u) << logs.text();
  EXPECT_EQ(logs.count("(size)"), 1u) << logs.text();
  EXPECT_EQ(logs.count("(not-finite)"), 1u) << logs.text();
  source->stop();
}

}  // namespace
}  // namespace fog::tracking
