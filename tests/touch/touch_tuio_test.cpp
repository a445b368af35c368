// TUIO 1.1 output decoded by liblo (an OSC implementation independent of our encoder): UDP bundles
// per frame, splitting over the size limit, and TCP with its length prefix.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <lo/lo.h>
#include <lo/lo_lowlevel.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <thread>

#include "fog/touch/tuio.hpp"

namespace fog::touch {
namespace {

constexpr auto kReceiveTimeout = std::chrono::seconds(20);

// What liblo decoded, message by message.
struct Decoded {
  std::mutex mutex;
  std::condition_variable cv;
  std::vector<std::string> commands;     // "source", "alive", "set", "fseq" in order
  std::vector<std::vector<int>> alive;   // per alive message
  std::vector<std::vector<float>> sets;  // id (as float), x, y, X, Y, m
  std::vector<int> fseq;
  std::vector<std::string> sources;
  std::string bad;  // a message that did not fit TUIO 1.1
};

int on_2dcur(const char*, const char* types, lo_arg** argv, int argc, lo_message, void* user) {
  auto* d = static_cast<Decoded*>(user);
  std::lock_guard lock(d->mutex);
  if (argc < 1 || types[0] != 's') {
    d->bad = "no command";
    return 0;
  }
  std::string cmd = &argv[0]->s;
  d->commands.push_back(cmd);
  if (cmd == "source") {
    if (argc != 2 || std::string(types) != "ss")
      d->bad = "source types " + std::string(types);
    else
      d->sources.push_back(&argv[1]->s);
  } else if (cmd == "alive") {
    std::vector<int> ids;
    for (int i = 1; i < argc; ++i) {
      if (types[i] != 'i') d->bad = "alive types";
      ids.push_back(argv[i]->i);
    }
    d->alive.push_back(ids);
  } else if (cmd == "set") {
    if (std::string(types) != "sifffff") {
      d->bad = "set types " + std::string(types);
    } else {
      d->sets.push_back({static_cast<float>(argv[1]->i), argv[2]->f, argv[3]->f, argv[4]->f, argv[5]->f, argv[6]->f});
    }
  } else if (cmd == "fseq") {
    if (std::string(types) != "si")
      d->bad = "fseq types";
    else
      d->fseq.push_back(argv[1]->i);
  } else {
    d->bad = "unknown command " + cmd;
  }
  d->cv.notify_all();
  return 0;
}

void on_error(int num, const char* msg, const char* where) {
  ADD_FAILURE() << "liblo error " << num << ": " << (msg ? msg : "") << " at " << (where ? where : "");
}

template <class Pred>
bool wait_for(Decoded& d, Pred pred) {
  std::unique_lock lock(d.mutex);
  return d.cv.wait_for(lock, kReceiveTimeout, [&] { return pred(); });
}

std::vector<TouchPoint> touches(int n) {
  std::vector<TouchPoint> out;
  for (int i = 0; i < n; ++i) {
    TouchPoint p;
    p.id = static_cast<uint32_t>(10 + i);
    p.position_norm = {0.1 + 0.01 * i, 0.9 - 0.01 * i};
    p.velocity_norm = {0.5, -0.25};
    p.accel_norm = 2.0;
    out.push_back(p);
  }
  return out;
}

TEST(Tuio, UdpBundlesDecodeWithLiblo) {
  Decoded d;
  lo_server_thread st = lo_server_thread_new_with_proto(nullptr, LO_UDP, on_error);
  ASSERT_NE(st, nullptr);
  lo_server_thread_add_method(st, "/tuio/2Dcur", nullptr, on_2dcur, &d);
  ASSERT_EQ(lo_server_thread_start(st), 0);
  TuioOptions o;
  o.port = lo_server_thread_get_port(st);
  auto sender = TuioSender::create(o);
  ASSERT_TRUE(sender) << sender.error().message;
  (*sender)->send(touches(2));
  (*sender)->send({});
  ASSERT_TRUE(wait_for(d, [&] { return d.fseq.size() >= 2; }));
  lo_server_thread_stop(st);
  lo_server_thread_free(st);
  EXPECT_EQ(d.bad, "");
  std::vector<std::string> expected{"source", "alive", "set", "set", "fseq", "source", "alive", "fseq"};
  EXPECT_EQ(d.commands, expected);
  ASSERT_EQ(d.alive.size(), 2u);
  EXPECT_EQ(d.alive[0], (std::vector<int>{10, 11}));
  EXPECT_TRUE(d.alive[1].empty());
  ASSERT_EQ(d.sets.size(), 2u);
  EXPECT_FLOAT_EQ(d.sets[1][0], 11.0f);
  EXPECT_FLOAT_EQ(d.sets[1][1], 0.11f);
  EXPECT_FLOAT_EQ(d.sets[1][2], 0.89f);
  EXPECT_FLOAT_EQ(d.sets[1][3], 0.5f);
  EXPECT_FLOAT_EQ(d.sets[1][4], -0.25f);
  EXPECT_FLOAT_EQ(d.sets[1][5], 2.0f);
  EXPECT_EQ(d.fseq, (std::vector<int>{1, 2}));
  ASSERT_FALSE(d.sources.empty());
  EXPECT_EQ(d.sources[0].rfind("fogscreen@", 0), 0u);
}

TEST(Tuio, LargeFramesSplitUnderTheLimit) {
  auto t = touches(60);
  auto bundles = encode_tuio_frame(t, 7, "fogscreen@test", 512);
  ASSERT_GT(bundles.size(), 1u);
  for (const auto& b : bundles) EXPECT_LE(b.size(), 512u);
  // Every bundle decodes (liblo) to source, the full alive list, some sets and the same fseq.
  Decoded d;
  lo_server s = lo_server_new_with_proto(nullptr, LO_UDP, on_error);
  ASSERT_NE(s, nullptr);
  lo_server_add_method(s, "/tuio/2Dcur", nullptr, on_2dcur, &d);
  for (auto& b : bundles) {
    EXPECT_GT(lo_server_dispatch_data(s, b.data(), b.size()), 0);
  }
  lo_server_free(s);
  EXPECT_EQ(d.bad, "");
  EXPECT_EQ(d.sets.size(), 60u);
  EXPECT_EQ(d.alive.size(), bundles.size());
  for (const auto& a : d.alive) EXPECT_EQ(a.size(), 60u);
  for (int f : d.fseq) EXPECT_EQ(f, 7);
  for (size_t i = 0; i < d.sets.size(); ++i) EXPECT_FLOAT_EQ(d.sets[i][0], 10.0f + i);
}

TEST(Tuio, TcpFramesCarryABigEndianLength) {
  TuioOptions o;
  o.tcp = true;
  o.port = 0;  // any free port
  auto sender = TuioSender::create(o);
  ASSERT_TRUE(sender) << sender.error().message;
  int port = (*sender)->port();
  ASSERT_GT(port, 0);
  int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)), 0);
  timeval tv{20, 0};
  setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof(tv));
  // The listener accepts on the next send; keep sending frames until one arrives.
  Decoded d;
  lo_server s = lo_server_new_with_proto(nullptr, LO_UDP, on_error);
  lo_server_add_method(s, "/tuio/2Dcur", nullptr, on_2dcur, &d);
  auto read_exact = [&](char* buf, size_t n) {
    size_t got = 0;
    while (got < n) {
      ssize_t r = recv(fd, buf + got, n - got, 0);
      if (r <= 0) return false;
      got += static_cast<size_t>(r);
    }
    return true;
  };
  std::thread feeder([&] {
    for (int i = 0; i < 200 && (*sender)->stats().tcp_clients == 0; ++i) {
      (*sender)->send(touches(1));
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    (*sender)->send(touches(3));
  });
  feeder.join();
  ASSERT_EQ((*sender)->stats().tcp_clients, 1u);
  // Read frames until the 3-touch one.
  bool found = false;
  for (int frames = 0; frames < 400 && !found; ++frames) {
    unsigned char len_be[4];
    ASSERT_TRUE(read_exact(reinterpret_cast<char*>(len_be), 4));
    uint32_t len = (uint32_t{len_be[0]} << 24) | (uint32_t{len_be[1]} << 16) | (uint32_t{len_be[2]} << 8) | len_be[3];
    ASSERT_GT(len, 16u);
    ASSERT_LT(len, 65536u);
    std::string buf(len, '\0');
    ASSERT_TRUE(read_exact(buf.data(), len));
    ASSERT_GT(lo_server_dispatch_data(s, buf.data(), len), 0);
    found = !d.alive.empty() && d.alive.back().size() == 3;
  }
  EXPECT_TRUE(found);
  EXPECT_EQ(d.bad, "");
  lo_server_free(s);
  close(fd);
}

TEST(Tuio, BadHostIsAClearError) {
  TuioOptions o;
  o.host = "no-such-host.invalid";
  auto sender = TuioSender::create(o);
  ASSERT_FALSE(sender);
  EXPECT_NE(sender.error().message.find("no-such-host.invalid:3333"), std::string::npos) << sender.error().message;
}

}  // namespace
}  // namespace fog::touch
