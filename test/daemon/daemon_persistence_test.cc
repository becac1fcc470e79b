// The AP map on disk: kill -9 and restart brings the map back from the
// checkpoint; a corrupt or incompatible checkpoint is set aside and reported;
// SIGTERM saves the map; a failing state directory does not stop estimation;
// save_map / load_map / reset over the control socket.
#include <dirent.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "daemon_harness.h"
#include "sim_feed.h"
#include "viwid/io/map_file.h"

namespace viwid::daemon::testing {
namespace {

const Feed& SharedFeed() {
  static const Feed feed = [] {
    FeedOptions fo;
    fo.duration_s = 60;
    fo.bearing_error_scale = 0.3;
    return MakeFeed(fo);
  }();
  return feed;
}

// Starts `d`, replays the shared feed into it and waits until the estimator
// knows some APs.
void StartAndMap(DaemonProcess* d, const std::string& extra_config, v1::Status* status) {
  d->SetConfig(MatchingConfigText(SharedFeed().run) + extra_config);
  std::string error;
  ASSERT_TRUE(d->Start(&error)) << error;
  Subscriber sub(d->context(), d->publish_endpoint(), {"pose", "status"});
  ASSERT_TRUE(WaitForTopic(&sub, "status", std::chrono::seconds(5)));
  Producer producer(d->context(), d->input_endpoint());
  std::vector<v1::PoseEstimate> poses;
  ASSERT_TRUE(Replay(&producer, &sub, SharedFeed().envelopes, 50, &poses));
  auto s = WaitForStatus(
      d, [](const v1::Status& st) { return st.num_aps() >= 2; }, std::chrono::seconds(5));
  ASSERT_TRUE(s.has_value());
  ASSERT_GE(s->num_aps(), 2u) << s->DebugString();
  *status = *s;
}

v1::ApMap GetMap(DaemonProcess* d) {
  v1::Request req;
  req.mutable_get_map();
  auto reply = d->Request(req);
  EXPECT_TRUE(reply.has_value());
  EXPECT_TRUE(reply && reply->ok());
  return reply ? reply->map() : v1::ApMap();
}

// APs with a position in get_map, once its snapshot (refreshed every
// map_interval_s) shows any.
int WaitForPositionedAps(DaemonProcess* d) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  int n = 0;
  while (std::chrono::steady_clock::now() < deadline) {
    if (auto map = d->GetMap()) n = CountPositioned(*map);
    if (n > 0) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return n;
}

std::vector<std::string> FilesIn(const std::string& dir) {
  std::vector<std::string> out;
  if (DIR* d = opendir(dir.c_str())) {
    while (dirent* e = readdir(d)) {
      if (e->d_name[0] != '.') out.push_back(e->d_name);
    }
    closedir(d);
  }
  return out;
}

TEST(DaemonPersistence, KillNineThenRestartRestoresTheMapFromTheCheckpoint) {
  DaemonProcess d;
  v1::Status s;
  StartAndMap(
      &d, "persistence { checkpoint_interval_s: 0.2 }\nestimator { max_solve_time_s: 10 }\n", &s);
  // Wait for a checkpoint that holds the APs with a position (checkpoints
  // leave out APs still buffering).
  const int positioned = WaitForPositionedAps(&d);
  ASSERT_GE(positioned, 1);
  v1::MapFile file;
  std::string error;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (std::chrono::steady_clock::now() < deadline) {
    if (io::ReadMapFile(d.checkpoint_path(), &file, &error) &&
        file.map().aps_size() >= positioned) {
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ASSERT_GE(file.map().aps_size(), positioned) << error;

  d.Kill9();
  std::string start_error;
  ASSERT_TRUE(d.Start(&start_error)) << start_error;
  // Before any input, the map is the checkpoint's.
  const v1::ApMap restored = GetMap(&d);
  ASSERT_EQ(restored.aps_size(), file.map().aps_size());
  for (int i = 0; i < restored.aps_size(); ++i) {
    bool found = false;
    for (const auto& ap : file.map().aps()) {
      if (ap.ap_mac() != restored.aps(i).ap_mac()) continue;
      found = true;
      EXPECT_NEAR(ap.position().x(), restored.aps(i).position().x(), 1e-9);
      EXPECT_NEAR(ap.position().y(), restored.aps(i).position().y(), 1e-9);
    }
    EXPECT_TRUE(found) << restored.aps(i).ap_mac();
  }
  auto after = d.Status();
  ASSERT_TRUE(after.has_value());
  EXPECT_EQ(after->num_aps(), static_cast<uint32_t>(file.map().aps_size()));
  EXPECT_EQ(MapValue(after->counters(), "persistence/loaded_aps"),
            static_cast<uint64_t>(file.map().aps_size()));
  EXPECT_NE(d.Log().find("relocalizing"), std::string::npos) << d.Log();
  EXPECT_EQ(d.Terminate(std::chrono::seconds(2)), 0);
}

TEST(DaemonPersistence, CorruptCheckpointIsSetAsideAndReported) {
  DaemonProcess d;
  ASSERT_EQ(system(("mkdir -p " + d.state_dir()).c_str()), 0);
  std::ofstream(d.checkpoint_path()) << "VIWIDMAP but not really a map file";
  std::string error;
  ASSERT_TRUE(d.Start(&error)) << error;
  auto s = d.Status();
  ASSERT_TRUE(s.has_value());
  EXPECT_EQ(MapValue(s->counters(), "persistence/checkpoint_set_aside"), 1u);
  EXPECT_NE(s->checkpoint_error().find("corrupt-"), std::string::npos) << s->checkpoint_error();
  EXPECT_EQ(s->num_aps(), 0u);
  bool aside = false;
  for (const auto& f : FilesIn(d.state_dir())) {
    if (f.rfind("ap_map.bin.corrupt-", 0) == 0) {
      aside = true;
      std::ifstream in(d.state_dir() + "/" + f);
      std::string content((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
      EXPECT_EQ(content, "VIWIDMAP but not really a map file");
    }
  }
  EXPECT_TRUE(aside);
  EXPECT_NE(d.Log().find("moved it to"), std::string::npos) << d.Log();
  EXPECT_EQ(d.Terminate(std::chrono::seconds(2)), 0);
}

TEST(DaemonPersistence, IncompatibleVersionIsSetAsideToo) {
  DaemonProcess d;
  ASSERT_EQ(system(("mkdir -p " + d.state_dir()).c_str()), 0);
  v1::MapFile file;
  file.mutable_map()->add_aps()->set_ap_mac("ap");
  std::string bytes = io::EncodeMapFile(file);
  bytes[8] = 99;  // format version 99
  std::ofstream(d.checkpoint_path(), std::ios::binary) << bytes;
  std::string error;
  ASSERT_TRUE(d.Start(&error)) << error;
  auto s = d.Status();
  ASSERT_TRUE(s.has_value());
  EXPECT_EQ(MapValue(s->counters(), "persistence/checkpoint_set_aside"), 1u);
  EXPECT_EQ(s->num_aps(), 0u);
  EXPECT_EQ(d.Terminate(std::chrono::seconds(2)), 0);
}

TEST(DaemonPersistence, SigtermSavesTheMapWithinTwoSeconds) {
  DaemonProcess d;
  v1::Status s;
  // No periodic checkpoint during the test: only the final one can write it.
  StartAndMap(
      &d, "persistence { checkpoint_interval_s: 3600 }\nestimator { max_solve_time_s: 10 }\n", &s);
  const int positioned = WaitForPositionedAps(&d);
  ASSERT_GE(positioned, 1);
  double seconds = 0;
  EXPECT_EQ(d.Terminate(std::chrono::seconds(2), &seconds), 0) << d.Log();
  std::cout << "stopped in " << seconds << " s" << std::endl;
  v1::MapFile file;
  std::string error;
  ASSERT_TRUE(io::ReadMapFile(d.checkpoint_path(), &file, &error)) << error;
  EXPECT_GE(file.map().aps_size(), positioned);
}

TEST(DaemonPersistence, FailingStateDirIsReportedAndEstimationGoesOn) {
  DaemonProcess d;
  // A state directory below a regular file cannot be created (even by root).
  std::ofstream(d.dir() + "/not-a-dir") << "x";
  std::string error;
  ASSERT_TRUE(d.Start(&error, {"--state_dir=" + d.dir() + "/not-a-dir/state"})) << error;
  auto s = WaitForStatus(
      &d, [](const v1::Status& st) { return !st.checkpoint_error().empty(); },
      std::chrono::seconds(8));
  ASSERT_TRUE(s.has_value());
  EXPECT_NE(s->checkpoint_error().find("not-a-dir"), std::string::npos) << s->checkpoint_error();
  // Poses still flow.
  Subscriber sub(d.context(), d.publish_endpoint(), {"pose", "status"});
  ASSERT_TRUE(WaitForTopic(&sub, "status", std::chrono::seconds(5)));
  Producer producer(d.context(), d.input_endpoint());
  std::vector<v1::Envelope> odo;
  for (int i = 0; i < 20; ++i) odo.push_back(OdometryAt(1'000'000'000 + i * 10'000'000, 0, 0, 0));
  std::vector<v1::PoseEstimate> poses;
  EXPECT_TRUE(Replay(&producer, &sub, odo, 10, &poses));
  EXPECT_EQ(poses.size(), 20u);
  EXPECT_EQ(d.Terminate(std::chrono::seconds(2)), 0);
}

TEST(DaemonPersistence, SaveResetAndLoadOverControl) {
  DaemonProcess d;
  v1::Status s;
  StartAndMap(&d, "", &s);
  // A file name: resolved in the state directory (map_path.h).
  const std::string path = d.state_dir() + "/saved.map";
  v1::Request save;
  save.set_request_id(11);
  save.mutable_save_map()->set_path("saved.map");
  auto reply = d.Request(save);
  ASSERT_TRUE(reply.has_value());
  ASSERT_TRUE(reply->ok()) << reply->error();
  EXPECT_EQ(reply->request_id(), 11u);
  EXPECT_EQ(reply->path(), path);

  v1::Request reset;
  reset.mutable_reset()->set_keep_map(false);
  reply = d.Request(reset);
  ASSERT_TRUE(reply && reply->ok()) << (reply ? reply->error() : "no reply");
  EXPECT_EQ(GetMap(&d).aps_size(), 0);

  v1::Request load;
  load.mutable_load_map()->set_path(path);
  reply = d.Request(load);
  ASSERT_TRUE(reply && reply->ok()) << (reply ? reply->error() : "no reply");
  v1::MapFile file;
  std::string error;
  ASSERT_TRUE(io::ReadMapFile(path, &file, &error)) << error;
  EXPECT_EQ(GetMap(&d).aps_size(), file.map().aps_size());

  v1::Request no_dir;
  no_dir.mutable_save_map()->set_path("no/such/dir.map");
  reply = d.Request(no_dir);
  ASSERT_TRUE(reply.has_value());
  EXPECT_FALSE(reply->ok());
  v1::Request missing;
  missing.mutable_load_map()->set_path("missing.map");
  reply = d.Request(missing);
  ASSERT_TRUE(reply.has_value());
  EXPECT_FALSE(reply->ok());
  EXPECT_NE(reply->error().find("missing.map"), std::string::npos) << reply->error();
  EXPECT_EQ(d.Terminate(std::chrono::seconds(2)), 0);
}

// The control socket reaches map files in the state directory, and in the
// directories persistence.map_dirs lists, only: every other path is refused
// with its rule named and counted, and no file appears there.
TEST(DaemonPersistence, MapPathsOverControlStayInsideTheDaemonsDirectories) {
  DaemonProcess d;
  namespace fs = std::filesystem;
  fs::create_directories(d.state_dir());
  fs::create_directories(d.dir() + "/maps");
  fs::create_directories(d.dir() + "/elsewhere");
  fs::create_directory_symlink(d.dir() + "/elsewhere", d.state_dir() + "/out");
  d.SetConfig("persistence { map_dirs: \"" + d.dir() + "/maps\" }\n");
  std::string error;
  ASSERT_TRUE(d.Start(&error)) << error;
  auto request = [&](bool save, const std::string& path) {
    v1::Request req;
    if (save) {
      req.mutable_save_map()->set_path(path);
    } else {
      req.mutable_load_map()->set_path(path);
    }
    auto reply = d.Request(req);
    EXPECT_TRUE(reply.has_value()) << path;
    return reply.value_or(v1::Reply());
  };

  // Allowed: a name (the state directory), an absolute path in a listed directory.
  v1::Reply r = request(true, "named.map");
  EXPECT_TRUE(r.ok()) << r.error();
  EXPECT_TRUE(fs::exists(d.state_dir() + "/named.map"));
  const std::string listed = d.dir() + "/maps/listed.map";
  r = request(true, listed);
  EXPECT_TRUE(r.ok()) << r.error();
  EXPECT_EQ(r.path(), listed);
  r = request(false, listed);
  EXPECT_TRUE(r.ok()) << r.error();

  // Refused, each naming its rule; nothing is written outside.
  r = request(true, "../escape.map");
  EXPECT_FALSE(r.ok());
  EXPECT_NE(r.error().find("'..' is not allowed"), std::string::npos) << r.error();
  EXPECT_FALSE(fs::exists(d.dir() + "/escape.map"));
  r = request(true, d.dir() + "/elsewhere/absolute.map");
  EXPECT_FALSE(r.ok());
  EXPECT_NE(r.error().find("absolute paths must lie in the state directory"), std::string::npos)
      << r.error();
  EXPECT_FALSE(fs::exists(d.dir() + "/elsewhere/absolute.map"));
  r = request(true, "out/through-link.map");
  EXPECT_FALSE(r.ok());
  EXPECT_NE(r.error().find("through a symlink"), std::string::npos) << r.error();
  EXPECT_FALSE(fs::exists(d.dir() + "/elsewhere/through-link.map"));
  // load_map would follow a symlinked file out of the state directory.
  fs::copy_file(listed, d.dir() + "/elsewhere/secret.map");
  fs::create_symlink(d.dir() + "/elsewhere/secret.map", d.state_dir() + "/secret.map");
  r = request(false, "secret.map");
  EXPECT_FALSE(r.ok());
  EXPECT_NE(r.error().find("is a symlink leading out of"), std::string::npos) << r.error();
  r = request(false, "/etc/passwd");
  EXPECT_FALSE(r.ok());
  EXPECT_NE(r.error().find("absolute paths must lie in"), std::string::npos) << r.error();

  const auto s = WaitForStatus(
      &d,
      [](const v1::Status& st) { return MapValue(st.rejected(), "control/path_symlink") >= 2; },
      std::chrono::seconds(5));
  ASSERT_TRUE(s.has_value());
  EXPECT_EQ(MapValue(s->rejected(), "control/path_parent"), 1u);
  EXPECT_EQ(MapValue(s->rejected(), "control/path_outside"), 2u);
  EXPECT_EQ(MapValue(s->rejected(), "control/path_symlink"), 2u);
  EXPECT_EQ(d.Terminate(std::chrono::seconds(2)), 0);
}

}  // namespace
}  // namespace viwid::daemon::testing
