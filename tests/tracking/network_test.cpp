// The network trackers through real loopback sockets with the emulated senders: opentrack UDP and
// the VRPN TCP protocol, including malformed packets and a server that drops and comes back.
#include <gtest/gtest.h>

#include <link.h>

#include <condition_variable>
#include <string>
#include <mutex>
#include <thread>

#include "sample_collector.hpp"
#include "fog/tracking/head_tracker.hpp"
#include "fog/tracking/opentrack.hpp"
#include "fog/tracking/tracking_config.hpp"
#include "fog/tracking/vrpn.hpp"

namespace fog::tracking {
namespace {

using test::eventually;
using test::kWaitS;

using test::Collector;

TEST(OpentrackUdp, ReceivesDatagramsAndCountsRejects) {
  auto source = make_opentrack_source("127.0.0.1", 0);
  Collector c;
  ASSERT_TRUE(source->start(c.callback()));
  int port = opentrack_bound_port(*source);
  ASSERT_GT(port, 0);
  auto sender = OpentrackSender::open("127.0.0.1", port);
  ASSERT_TRUE(sender) << sender.error().message;
  // Malformed first, then one good datagram: all of the bad ones must be counted, none delivered.
  std::vector<uint8_t> short_packet(40, 0);
  ASSERT_TRUE((*sender)->send_raw(short_packet));
  std::vector<uint8_t> long_packet(56, 0);
  ASSERT_TRUE((*sender)->send_raw(long_packet));
  ASSERT_TRUE((*sender)->send({std::nan(""), 0, 0, 0, 0, 0}));
  ASSERT_TRUE((*sender)->send({0, 0, 1e5, 0, 0, 0}));
  ASSERT_TRUE((*sender)->send({10, 20, 150, 5, 0, 0}));
  auto got = c.wait_for(1);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_NEAR((got[0].position_m - Vec3(0.1, 0.2, 1.5)).norm(), 0, 1e-12);
  ASSERT_TRUE(eventually([&] { return source->stats().rejected == 4; }));
  auto st = source->stats();
  EXPECT_EQ(st.rejected_by_reason["size"], 2u);
  EXPECT_EQ(st.rejected_by_reason["not-finite"], 1u);
  EXPECT_EQ(st.rejected_by_reason["out-of-range"], 1u);
  EXPECT_TRUE(st.connected);
  for (int i = 0; i < 20; ++i) ASSERT_TRUE((*sender)->send({double(i), 0, 100, 0, 0, 0}));
  EXPECT_EQ(c.wait_for(21).size(), 21u);  // UDP on loopback: nothing lost at this rate
  source->stop();
  EXPECT_FALSE(source->stats().connected);
}

TEST(OpentrackUdp, BindFailureNamesTheAddress) {
  auto a = make_opentrack_source("127.0.0.1", 0);
  ASSERT_TRUE(a->start({}));
  auto b = make_opentrack_source("127.0.0.1", opentrack_bound_port(*a));
  auto st = b->start({});
  ASSERT_FALSE(st);
  EXPECT_NE(st.error().message.find("127.0.0.1:" + std::to_string(opentrack_bound_port(*a))), std::string::npos);
  EXPECT_FALSE(make_opentrack_source("not a host!", 4242)->start({}));
}

TEST(VrpnTcp, ReceivesTrackerReportsForTheChosenSensor) {
  auto server = VrpnTestServer::start("Head");
  ASSERT_TRUE(server) << server.error().message;
  VrpnClientOptions o;
  o.port = (*server)->port();
  o.tracker = "Head";
  o.sensor = 1;
  auto source = make_vrpn_source(o);
  Collector c;
  ASSERT_TRUE(source->start(c.callback()));
  ASSERT_TRUE((*server)->wait_for_clients(1, kWaitS));
  ASSERT_TRUE(eventually([&] { return source->stats().connected; }));
  ASSERT_TRUE((*server)->send_pose({0, {9, 9, 9}, {0, 0, 0, 1}}));  // another sensor: ignored
  Eigen::Quaterniond q(Eigen::AngleAxisd(0.3, Vec3::UnitY()));
  ASSERT_TRUE((*server)->send_pose({1, {0.25, 1.6, 2.0}, {q.x(), q.y(), q.z(), q.w()}}));
  auto got = c.wait_for(1);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_NEAR((got[0].position_m - Vec3(0.25, 1.6, 2.0)).norm(), 0, 1e-12);
  ASSERT_TRUE(got[0].orientation);
  EXPECT_NEAR(got[0].orientation->angularDistance(q), 0, 1e-9);
  for (int i = 0; i < 50; ++i) ASSERT_TRUE((*server)->send_pose({1, {0.01 * i, 1.6, 2.0}, {0, 0, 0, 1}}));
  EXPECT_EQ(c.wait_for(51).size(), 51u);  // TCP: every report arrives, in order
  source->stop();
}

TEST(VrpnTcp, RejectsBadReportsAndReconnectsAfterAFramingError) {
  auto server = VrpnTestServer::start("Tracker0");
  ASSERT_TRUE(server);
  VrpnClientOptions o;
  o.port = (*server)->port();
  o.reconnect_interval_s = 0.05;
  auto source = make_vrpn_source(o);
  Collector c;
  ASSERT_TRUE(source->start(c.callback()));
  ASSERT_TRUE((*server)->wait_for_clients(1, kWaitS));
  // A NaN report and a wrong-size report are counted and dropped; the stream stays up.
  ASSERT_TRUE((*server)->send_pose({0, {std::nan(""), 0, 0}, {0, 0, 0, 1}}));
  std::vector<uint8_t> short_payload(40, 0);
  auto bad = encode_vrpn_message(0, 0, short_payload);
  ASSERT_TRUE((*server)->send_raw(bad));
  // A message of an undescribed type id is refused too.
  auto undescribed = encode_vrpn_message(0, 77, encode_vrpn_pos_quat({0, {0, 0, 1}, {0, 0, 0, 1}}));
  ASSERT_TRUE((*server)->send_raw(undescribed));
  ASSERT_TRUE((*server)->send_pose({0, {0, 0, 1}, {0, 0, 0, 1}}));
  ASSERT_EQ(c.wait_for(1).size(), 1u);
  auto st = source->stats();
  EXPECT_EQ(st.rejected_by_reason["not-finite"], 1u);
  EXPECT_EQ(st.rejected_by_reason["size"], 1u);
  EXPECT_EQ(st.rejected_by_reason["undescribed"], 1u);
  // An impossible length breaks TCP framing: the client drops the connection and comes back.
  std::vector<uint8_t> garbage(24, 0xff);
  ASSERT_TRUE((*server)->send_raw(garbage));
  ASSERT_TRUE((*server)->wait_for_clients(2, kWaitS));
  EXPECT_EQ(source->stats().rejected_by_reason["framing"], 1u);
  ASSERT_TRUE(eventually([&] { return source->stats().connected; }));
  // Wait until the new connection is the one the server talks to (the old socket is still listed).
  (*server)->drop_clients();
  ASSERT_TRUE((*server)->wait_for_clients(3, kWaitS));
  ASSERT_TRUE((*server)->send_pose({0, {0, 0, 2}, {0, 0, 0, 1}}));
  auto got = c.wait_for(2);
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[1].position_m.z(), 2);
  source->stop();
}

TEST(VrpnTcp, StartsBeforeTheServerAndConnectsWhenItAppears) {
  // Find a free port, then start the client against it with no server listening yet.
  int port = 0;
  {
    auto probe = VrpnTestServer::start();
    ASSERT_TRUE(probe);
    port = (*probe)->port();
  }
  VrpnClientOptions o;
  o.port = port;
  o.reconnect_interval_s = 0.05;
  auto source = make_vrpn_source(o);
  Collector c;
  ASSERT_TRUE(source->start(c.callback()));
  EXPECT_FALSE(source->stats().connected);
  auto server = VrpnTestServer::start("Tracker0", port);
  ASSERT_TRUE(server) << server.error().message;
  ASSERT_TRUE((*server)->wait_for_clients(1, kWaitS));
  ASSERT_TRUE((*server)->send_pose({0, {0, 1, 2}, {0, 0, 0, 1}}));
  EXPECT_EQ(c.wait_for(1).size(), 1u);
  source->stop();
}

bool library_loaded(const std::string& name) {
  struct Search {
    std::string name;
    bool found = false;
  } search{name};
  dl_iterate_phdr(
      [](dl_phdr_info* info, size_t, void* data) {
        auto* s = static_cast<Search*>(data);
        if (info->dlpi_name && std::string(info->dlpi_name).find(s->name) != std::string::npos) s->found = true;
        return 0;
      },
      &search);
  return search.found;
}

// This binary links fog::tracking only: OpenCV comes in with the first camera source, through
// fog::tracking_camera, and not before (docs/architecture.md, "Apps").
TEST(CameraLibrary, OpensOnTheFirstCameraSourceOnly) {
  TrackingConfig path;
  path.source = "opentrack";
  ASSERT_TRUE(make_head_source(path, "."));
  EXPECT_FALSE(library_loaded("libopencv_videoio"));
  EXPECT_FALSE(library_loaded("libfog_tracking_camera"));
  TrackingConfig camera;
  camera.source = "camera-face";
  camera.camera.video_file = "no-such-video.avi";
  auto source = make_head_source(camera, "/nonexistent");
  ASSERT_FALSE(source);  // the camera library's own check of the file
  EXPECT_NE(source.error().message.find("no-such-video.avi: video file not found"), std::string::npos)
      << source.error().message;
  EXPECT_TRUE(library_loaded("libfog_tracking_camera"));
  EXPECT_TRUE(library_loaded("libopencv_videoio"));
}

// ---- several viewers ------------------------------------------------------------------------

// Two VRPN sensors (two tracked caps) configured as two viewers: each report becomes the viewer of
// its sensor, a third sensor is ignored; ids are fixed by the viewers list, not by arrival order.
TEST(VrpnTcp, TwoSensorsAreTwoViewers) {
  auto server = VrpnTestServer::start("Heads");
  ASSERT_TRUE(server) << server.error().message;
  TrackingConfig c;
  c.source = "vrpn";
  c.vrpn.port = (*server)->port();
  c.vrpn.tracker = "Heads";
  c.viewers = {{.name = "front visitor", .target = 4}, {.name = "back visitor", .target = 2}};
  c.max_viewers = 2;
  auto source = make_head_source(c, ".");
  ASSERT_TRUE(source) << source.error().message;
  EXPECT_NE((*source)->describe().find("sensors 4,2"), std::string::npos) << (*source)->describe();
  auto options = resolve_multi_head_options(c, ".");
  ASSERT_TRUE(options);
  HeadTracker tracker(std::move(*source), *options);
  Collector got;
  ASSERT_TRUE(tracker.start(got.callback(), HeadTracker::Deliver::kEvery));
  ASSERT_TRUE((*server)->wait_for_clients(1, kWaitS));
  ASSERT_TRUE(eventually([&] { return tracker.source_stats().connected; }));
  for (int i = 0; i < 20; ++i) {
    ASSERT_TRUE((*server)->send_pose({2, {0.2, 1.6, -1.5 + 0.01 * i}, {0, 0, 0, 1}}));  // behind the film
    ASSERT_TRUE((*server)->send_pose({9, {5, 5, 5}, {0, 0, 0, 1}}));                    // not a viewer
    ASSERT_TRUE((*server)->send_pose({4, {-0.3, 1.7, 1.2 - 0.01 * i}, {0, 0, 0, 1}}));  // in front
    // Paced like a tracker (reports read together share a stamp, and a filter takes one per stamp).
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  const auto samples = got.wait_for(40);
  ASSERT_EQ(samples.size(), 40u);
  for (const auto& s : samples) {
    ASSERT_TRUE(s.viewer_id == 0 || s.viewer_id == 1);
    EXPECT_EQ(s.target, s.viewer_id == 0 ? 4 : 2);
    EXPECT_EQ(s.side, s.viewer_id == 0 ? Side::kFront : Side::kBack);
  }
  const auto viewers = tracker.viewers(samples.back().stamp);
  ASSERT_EQ(viewers.size(), 2u);
  EXPECT_NEAR(viewers[0].sample.position_m.x(), -0.3, 0.05);
  EXPECT_NEAR(viewers[1].sample.position_m.x(), 0.2, 0.05);
  // The single-viewer call follows the longest-standing viewer.
  const int first = viewers[0].first_seen <= viewers[1].first_seen ? 0 : 1;
  EXPECT_EQ(tracker.at(samples.back().stamp)->viewer_id, first);
  EXPECT_EQ(tracker.viewer_stats().refused_target, 0u);  // sensor 9 never leaves the source
  tracker.stop();
}

// opentrack: one listener per configured viewer port, merged into one source.
TEST(OpentrackUdp, OneViewerPerPort) {
  // Ports for the two listeners: bind two ephemeral ones, note them, free them.
  int ports[2] = {0, 0};
  for (int& p : ports) {
    auto probe = make_opentrack_source("127.0.0.1", 0);
    ASSERT_TRUE(probe->start({}));
    p = opentrack_bound_port(*probe);
    probe->stop();
  }
  TrackingConfig c;
  c.source = "opentrack";
  c.viewers = {{.name = "a", .port = ports[0]}, {.name = "b", .port = ports[1]}};
  c.max_viewers = 2;
  auto source = make_head_source(c, ".");
  ASSERT_TRUE(source) << source.error().message;
  auto options = resolve_multi_head_options(c, ".");
  ASSERT_TRUE(options);
  HeadTracker tracker(std::move(*source), *options);
  Collector got;
  ASSERT_TRUE(tracker.start(got.callback(), HeadTracker::Deliver::kEvery));
  for (size_t i = 0; i < 2; ++i) {
    const HeadSource* child = merged_source_child(tracker.source(), i);
    ASSERT_TRUE(child);
    EXPECT_EQ(opentrack_bound_port(*child), ports[i]);
  }
  auto to_a = OpentrackSender::open("127.0.0.1", ports[0]);
  auto to_b = OpentrackSender::open("127.0.0.1", ports[1]);
  ASSERT_TRUE(to_a && to_b);
  for (int i = 0; i < 10; ++i) {
    ASSERT_TRUE((*to_b)->send({-20, 0, 140 + double(i), 0, 0, 0}));
    ASSERT_TRUE((*to_a)->send({30, 0, 150 + double(i), 0, 0, 0}));
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  const auto samples = got.wait_for(20);
  ASSERT_EQ(samples.size(), 20u);
  for (const auto& s : samples) {
    ASSERT_TRUE(s.viewer_id == 0 || s.viewer_id == 1);
    EXPECT_EQ(s.target, s.viewer_id);
    EXPECT_NEAR(s.position_m.x(), s.viewer_id == 0 ? 0.30 : -0.20, 1e-9);
  }
  EXPECT_EQ(tracker.source_stats().received, 20u);
  tracker.stop();
}

}  // namespace
}  // namespace fog::tracking
