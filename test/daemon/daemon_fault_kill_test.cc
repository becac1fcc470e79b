// kill -9 at seeded points of a run, then restart: the map comes back from
// the last checkpoint (never a corrupt or partial file), close to what
// get_map said just before the kill; a temporary file left by a checkpoint
// write that was killed before its rename is never used and is removed.

#include <cmath>
#include <fstream>
#include <random>

#include <gtest/gtest.h>

#include "fault_helpers.h"
#include "viwid/io/map_file.h"

namespace viwid::daemon::testing {
namespace {

// Generous: the tests share two cores with compilers.
constexpr double kCheckpointMaxAgeS = 5.0;
// How far an AP estimate may move in the data between the last checkpoint and
// the kill: a freshly triangulated AP still converges (seen: up to 1.2 m).
constexpr double kPositionToleranceM = 2.0;
// Every positioned AP at the end, against the simulated truth (seen: ~0.3 m
// without kills; an AP restored from a bad entry was 4-6 m off).
constexpr double kFinalApErrorM = 1.5;

bool Positioned(const v1::ApEstimate& ap) { return ap.state() != v1::AP_STATE_BUFFERING; }

// What the daemon's files may be after a kill: the checkpoint, or the
// temporary file of a checkpoint write cut short.
void ExpectOnlyCheckpointFiles(const DaemonProcess& d) {
  for (const auto& f : FilesIn(d.state_dir())) {
    EXPECT_TRUE(f == "ap_map.bin" || f.rfind(io::MapFileTemporaryPrefix("ap_map.bin"), 0) == 0)
        << f;
  }
}

TEST(DaemonFaultKill, KillNineAtSeededPointsRestoresTheLastCheckpoint) {
  const Feed& feed = OfficeFeed();
  const size_t n = feed.envelopes.size();
  // Kill points: one in each of three stretches after the first AP has a
  // position (~35% of the feed), each followed by a burst of envelopes sent
  // without waiting, so the daemon dies while busy (and, at the first, with
  // APs still buffering).
  std::mt19937_64 rng(8);
  std::vector<size_t> points;
  for (int i = 0; i < 3; ++i) points.push_back(n * (45 + 17 * i) / 100 + rng() % (n * 10 / 100));

  DaemonProcess d;
  d.SetConfig(FaultConfigText(feed));
  std::string error;
  ASSERT_TRUE(d.Start(&error)) << error;
  auto session = std::make_unique<Session>(&d);
  ASSERT_TRUE(session->live());
  size_t pos = 0;
  int restored_aps = 0;
  for (const size_t point : points) {
    const auto part = Slice(feed.envelopes, pos, point);
    ASSERT_TRUE(session->Replay(part));
    int64_t last_odometry_ns = 0;
    for (const auto& e : part) {
      if (e.has_odometry()) last_odometry_ns = e.odometry().timestamp_ns();
    }
    // get_map catches up with the data (its snapshot is up to
    // map_interval_s old), and the checkpoint with get_map within
    // kCheckpointMaxAgeS: it then holds every positioned AP get_map shows.
    std::optional<v1::ApMap> before;
    std::optional<v1::MapFile> caught_up;
    int positioned_before = 0;
    const auto deadline = std::chrono::steady_clock::now() +
                          std::chrono::milliseconds(static_cast<int>(kCheckpointMaxAgeS * 1000));
    do {
      before = d.GetMap();
      ASSERT_TRUE(before.has_value());
      caught_up = ReadCheckpoint(d, &error);
      int common = 0;
      if (caught_up) MaxXyDifference(caught_up->map(), *before, &common);
      positioned_before = CountPositioned(*before);
      if (before->timestamp_ns() >= last_odometry_ns && caught_up && common == positioned_before) {
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    } while (std::chrono::steady_clock::now() < deadline);
    ASSERT_TRUE(caught_up.has_value()) << error;
    ASSERT_GE(before->timestamp_ns(), last_odometry_ns);
    const size_t burst = rng() % 300;
    {
      // Its own socket with linger 0: what it has not delivered when the
      // daemon dies is lost with the crash, not handed to the next daemon.
      zmq::socket_t push(d.context(), zmq::socket_type::push);
      push.set(zmq::sockopt::linger, 0);
      push.connect(d.input_endpoint());
      for (const auto& e : Slice(feed.envelopes, point, point + burst)) {
        push.send(zmq::buffer(e.SerializeAsString()));
      }
      d.Kill9();
    }
    pos = point + burst;
    std::cout << "killed at envelope " << point << " + " << burst << " of " << n << ": get_map "
              << before->aps_size() << " APs, " << positioned_before << " positioned" << std::endl;

    // On disk: a checkpoint that reads (never a corrupt or partial one).
    ExpectOnlyCheckpointFiles(d);
    const std::optional<v1::MapFile> file = ReadCheckpoint(d, &error);
    ASSERT_TRUE(file.has_value()) << "a checkpoint was written but does not read: " << error;
    EXPECT_GE(file->saved_unix_ns(), caught_up->saved_unix_ns());
    // Close to what get_map said: the same positioned APs, moved a little.
    int common = 0;
    const double moved = MaxXyDifference(file->map(), *before, &common);
    std::cout << "  checkpoint: " << file->map().aps_size() << " APs, moved at most " << moved
              << " m" << std::endl;
    EXPECT_EQ(common, file->map().aps_size()) << "the checkpoint has APs get_map never had";
    EXPECT_GE(common, positioned_before) << "the checkpoint lost APs or is too old";
    EXPECT_LT(moved, kPositionToleranceM);
    EXPECT_EQ(CountPositioned(file->map()), file->map().aps_size()) << "a buffering AP was saved";

    session.reset();
    ASSERT_TRUE(d.Start(&error)) << error;
    const std::optional<v1::ApMap> restored = d.GetMap();
    const std::optional<v1::Status> after = d.Status();
    ASSERT_TRUE(restored && after);
    EXPECT_EQ(MapValue(after->counters(), "persistence/checkpoint_set_aside"), 0u);
    EXPECT_EQ(after->checkpoint_error(), "");
    // Exactly the checkpoint: the same APs at the same positions.
    EXPECT_EQ(MaxXyDifference(file->map(), *restored, &common), 0.0);
    EXPECT_EQ(common, file->map().aps_size());
    EXPECT_EQ(restored->aps_size(), file->map().aps_size());
    // Status says so from the first request on (it said 0 until the
    // estimator thread's first snapshot).
    EXPECT_EQ(after->num_aps(), static_cast<uint32_t>(file->map().aps_size()));
    EXPECT_EQ(MapValue(after->counters(), "persistence/loaded_aps"),
              static_cast<uint64_t>(file->map().aps_size()));
    restored_aps += restored->aps_size();
    session = std::make_unique<Session>(&d);
    ASSERT_TRUE(session->live());
  }
  EXPECT_GT(restored_aps, 0) << "no kill came after an AP had a position";

  const auto tail = Slice(feed.envelopes, pos, n);
  ASSERT_TRUE(session->Replay(tail));
  const std::optional<v1::ApMap> final_map = d.GetMap();
  ASSERT_TRUE(final_map.has_value());
  int positioned = 0;
  for (const auto& ap : final_map->aps()) {
    if (!Positioned(ap)) continue;
    ++positioned;
    for (const auto& truth : feed.run.aps) {
      if (truth.id != ap.ap_mac()) continue;
      const double err = std::hypot(ap.position().x() - truth.position.x(),
                                    ap.position().y() - truth.position.y());
      std::cout << "final " << ap.ap_mac() << ": " << err << " m from the truth" << std::endl;
      EXPECT_LT(err, kFinalApErrorM) << ap.DebugString();
    }
  }
  EXPECT_GE(positioned, 1);
  EXPECT_EQ(d.Terminate(std::chrono::seconds(2)), 0) << d.Log();
}

TEST(DaemonFaultKill, LeftoverTemporaryFromAKilledWriteIsNeverUsedAndRemoved) {
  const Feed& feed = OfficeFeed();
  DaemonProcess d;
  d.SetConfig(FaultConfigText(feed));
  std::string error;
  ASSERT_TRUE(d.Start(&error)) << error;
  {
    Session session(&d);
    ASSERT_TRUE(session.live());
    ASSERT_TRUE(session.Replay(Slice(feed.envelopes, 0, feed.envelopes.size() / 3)));
  }
  ASSERT_EQ(d.Terminate(std::chrono::seconds(2)), 0);
  const std::optional<v1::MapFile> good = ReadCheckpoint(d, &error);
  ASSERT_TRUE(good.has_value()) << error;
  ASSERT_GE(good->map().aps_size(), 1);

  // What kill -9 during a checkpoint write leaves: the temporary file, whole
  // or cut short, never renamed. A complete one with another map, and a half
  // one; plus a file of someone else's that must stay.
  const std::string prefix = d.state_dir() + "/" + io::MapFileTemporaryPrefix("ap_map.bin");
  v1::MapFile other;
  auto* fake = other.mutable_map()->add_aps();
  fake->set_ap_mac("02:de:ad:be:ef:00");
  fake->mutable_position()->set_x(99);
  std::ofstream(prefix + "Ab12Cd", std::ios::binary) << io::EncodeMapFile(other);
  const std::string bytes = io::EncodeMapFile(*good);
  std::ofstream(prefix + "Zz9Yy8", std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  std::ofstream(d.state_dir() + "/notes.txt") << "not ours";

  ASSERT_TRUE(d.Start(&error)) << error;
  const std::optional<v1::ApMap> restored = d.GetMap();
  ASSERT_TRUE(restored.has_value());
  int common = 0;
  EXPECT_EQ(MaxXyDifference(good->map(), *restored, &common), 0.0);
  EXPECT_EQ(common, good->map().aps_size());
  EXPECT_EQ(restored->aps_size(), good->map().aps_size()) << restored->DebugString();
  auto files = FilesIn(d.state_dir());
  std::sort(files.begin(), files.end());
  EXPECT_EQ(files, (std::vector<std::string>{"ap_map.bin", "notes.txt"}));
  const std::optional<v1::Status> s = d.Status();
  ASSERT_TRUE(s.has_value());
  EXPECT_EQ(MapValue(s->counters(), "persistence/stale_temporaries_removed"), 2u);
  EXPECT_EQ(MapValue(s->counters(), "persistence/checkpoint_set_aside"), 0u);
  EXPECT_NE(d.Log().find("never finished"), std::string::npos) << d.Log();
  EXPECT_EQ(d.Terminate(std::chrono::seconds(2)), 0);
}

}  // namespace
}  // namespace viwid::daemon::testing
