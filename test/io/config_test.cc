// Configuration: defaults, text-format parsing with positioned errors, file
// loading and range checks.
#include "viwid/io/config.h"

#include <google/protobuf/util/message_differencer.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <string>

namespace viwid::io {
namespace {

using google::protobuf::util::MessageDifferencer;

// A temporary file removed at the end of the test.
class TempFile {
 public:
  explicit TempFile(const std::string& content) {
    char name[] = "/tmp/viwid_config_test_XXXXXX";
    const int fd = mkstemp(name);
    EXPECT_GE(fd, 0);
    close(fd);
    path_ = name;
    std::ofstream(path_, std::ios::binary) << content;
  }
  ~TempFile() { std::remove(path_.c_str()); }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

TEST(ConfigTest, DefaultsAreExplicitAndValid) {
  const v1::DaemonConfig c = DefaultDaemonConfig();
  EXPECT_TRUE(c.has_endpoints() && c.endpoints().has_input_hwm());
  EXPECT_EQ(c.endpoints().input_hwm(), 10000);
  EXPECT_TRUE(c.frontend().has_algorithm());
  EXPECT_EQ(c.frontend().algorithm(), v1::FrontendConfig::PCAB);
  EXPECT_TRUE(c.estimator().has_window_s());
  EXPECT_DOUBLE_EQ(c.estimator().window_s(), 20.0);
  EXPECT_EQ(c.limits().max_message_bytes(), 1048576u);
  EXPECT_EQ(c.array().antenna_xy_size(), 0);  // repeated fields stay empty
  std::string error;
  EXPECT_TRUE(CheckDaemonConfig(c, &error)) << error;
  // Printed, every tunable appears.
  const std::string text = ConfigToText(c);
  EXPECT_NE(text.find("keyframe_translation_m: 0.3"), std::string::npos) << text;
  EXPECT_NE(text.find("algorithm: PCAB"), std::string::npos);
}

TEST(ConfigTest, EmptyTextGivesDefaults) {
  v1::DaemonConfig c;
  std::string error;
  ASSERT_TRUE(ParseDaemonConfig("", "empty", &c, &error)) << error;
  EXPECT_TRUE(MessageDifferencer::Equals(c, DefaultDaemonConfig()));
}

TEST(ConfigTest, OverridesKeepOtherDefaults) {
  const std::string text =
      "# a comment\n"
      "estimator { window_s: 30 loss: CAUCHY }\n"
      "endpoints { input: \"tcp://127.0.0.1:5555\" }\n"
      "array { layout: CUSTOM antenna_xy: [0, 0, 0.02, 0, 0, 0.02] }\n";
  v1::DaemonConfig c;
  std::string error;
  ASSERT_TRUE(ParseDaemonConfig(text, "t", &c, &error)) << error;
  EXPECT_DOUBLE_EQ(c.estimator().window_s(), 30.0);
  EXPECT_EQ(c.estimator().loss(), v1::EstimatorConfig::CAUCHY);
  EXPECT_DOUBLE_EQ(c.estimator().keyframe_interval_s(), 0.5);
  EXPECT_TRUE(c.estimator().has_keyframe_interval_s());
  EXPECT_EQ(c.endpoints().input(), "tcp://127.0.0.1:5555");
  EXPECT_EQ(c.endpoints().publish(), "");
  EXPECT_EQ(c.array().antenna_xy_size(), 6);
  EXPECT_TRUE(CheckDaemonConfig(c, &error)) << error;
}

// Each malformed text yields an error naming the source, line and column.
TEST(ConfigTest, ErrorsNameLineAndColumn) {
  struct Bad {
    const char* text;
    const char* prefix;  // "<source>:<line>:" (the column is where the parser noticed)
    const char* mention;
  };
  const Bad cases[] = {
      {"estimator {\n  window_s: 30\n  windw_s: 2\n}\n", "cfg:3:", "windw_s"},
      {"limits {\n  max_message_bytes 12\n}\n", "cfg:2:", "\":\""},
      {"frontend { algorithm: PCAB2 }", "cfg:1:", "PCAB2"},
      {"estimator { window_s: 1 window_s: 2 }", "cfg:1:", "window_s"},
      {"limits { max_message_bytes: -5 }", "cfg:1:", "integer"},
      {"\n\nbogus_section { }", "cfg:3:", "bogus_section"},
      // A removed setting is refused, not ignored (only its number is reserved).
      {"limits {\n  ingest_coalesce_ms: 5\n}\n", "cfg:2:", "ingest_coalesce_ms"},
      {"estimator { window_s: 1", "cfg:1:", ""},
  };
  for (const Bad& b : cases) {
    v1::DaemonConfig c = DefaultDaemonConfig();
    c.mutable_estimator()->set_window_s(7.0);
    std::string error;
    EXPECT_FALSE(ParseDaemonConfig(b.text, "cfg", &c, &error)) << b.text;
    EXPECT_EQ(error.rfind(b.prefix, 0), 0u) << b.text << " -> " << error;
    EXPECT_NE(error.find(b.mention), std::string::npos) << b.text << " -> " << error;
    EXPECT_DOUBLE_EQ(c.estimator().window_s(), 7.0) << "output touched on error";
  }
}

TEST(ConfigTest, LoadFromFile) {
  TempFile file("publish { status_interval_s: 0.25 }\n");
  v1::DaemonConfig c;
  std::string error;
  ASSERT_TRUE(LoadDaemonConfig(file.path(), &c, &error)) << error;
  EXPECT_DOUBLE_EQ(c.publish().status_interval_s(), 0.25);

  TempFile bad("publish {\n  status_intervall_s: 0.25\n}\n");
  EXPECT_FALSE(LoadDaemonConfig(bad.path(), &c, &error));
  EXPECT_EQ(error.rfind(bad.path() + ":2:", 0), 0u) << error;
  EXPECT_NE(error.find("status_intervall_s"), std::string::npos) << error;

  EXPECT_FALSE(LoadDaemonConfig("/nonexistent/viwidd.textproto", &c, &error));
  EXPECT_NE(error.find("/nonexistent/viwidd.textproto"), std::string::npos) << error;

  TempFile huge(std::string(kMaxConfigBytes + 10, ' '));
  EXPECT_FALSE(LoadDaemonConfig(huge.path(), &c, &error));
  EXPECT_NE(error.find("larger than"), std::string::npos) << error;
}

TEST(ConfigTest, TextRoundTrip) {
  v1::DaemonConfig c = DefaultDaemonConfig();
  c.mutable_estimator()->set_bearing_sigma_rad(0.05);
  c.mutable_endpoints()->set_runtime_dir("/run/x");
  v1::DaemonConfig back;
  std::string error;
  ASSERT_TRUE(ParseDaemonConfig(ConfigToText(c), "rt", &back, &error)) << error;
  EXPECT_TRUE(MessageDifferencer::Equals(c, back));
}

TEST(ConfigTest, RangeChecksNameTheField) {
  struct Bad {
    const char* text;
    const char* field;
  };
  const Bad cases[] = {
      {"estimator { window_s: 0 }", "estimator.window_s"},
      {"estimator { bearing_sigma_rad: nan }", "estimator.bearing_sigma_rad"},
      {"estimator { num_threads: 0 }", "estimator.num_threads"},
      {"estimator { loss: LOSS_UNSPECIFIED }", "estimator.loss"},
      {"frontend { window_s: -1 }", "frontend.window_s"},
      {"frontend { fft2d_peak: FFT2D_PEAK_UNSPECIFIED }", "frontend.fft2d_peak"},
      {"frontend { min_window_packets: 10 max_window_packets: 5 }", "frontend.max_window_packets"},
      {"frontend { max_window_packets: 100001 }", "frontend.max_window_packets"},
      {"frontend { grid_step_rad: 1e-9 }", "frontend.grid_step_rad"},
      {"frontend { grid_step_rad: 1 }", "frontend.grid_step_rad"},
      {"array { layout: CUSTOM antenna_xy: [0, 0, 1] }", "array.antenna_xy"},
      {"array { layout: LINEAR num_antennas: 1 }", "array.num_antennas"},
      {"array { mount_yaw_rad: inf }", "array.mount_*"},
      {"endpoints { input: \"localhost:5555\" }", "endpoints.input"},
      {"endpoints { publish_hwm: 0 }", "endpoints.publish_hwm"},
      // CurveZMQ needs both the server key and the allowed clients.
      {"endpoints { curve_secret_key_file: \"/k.secret\" }", "endpoints"},
      {"endpoints { curve_allowed_clients_dir: \"/clients\" }", "endpoints"},
      {"limits { max_message_bytes: 10 }", "limits.max_message_bytes"},
      {"limits { queue_capacity: 0 }", "limits.queue_capacity"},
      {"publish { map_interval_s: 0 }", "publish.map_interval_s"},
      {"persistence { checkpoint_interval_s: 0 }", "persistence.checkpoint_interval_s"},
      {"persistence { map_dirs: \"maps\" }", "persistence.map_dirs"},
      {"persistence { map_dirs: \"/srv/maps\" map_dirs: \"\" }", "persistence.map_dirs"},
  };
  for (const Bad& b : cases) {
    v1::DaemonConfig c;
    std::string error;
    ASSERT_TRUE(ParseDaemonConfig(b.text, "t", &c, &error)) << b.text << ": " << error;
    EXPECT_FALSE(CheckDaemonConfig(c, &error)) << b.text;
    EXPECT_EQ(error.rfind(std::string(b.field) + ":", 0), 0u) << b.text << " -> " << error;
  }
}

}  // namespace
}  // namespace viwid::io
