// The `viwid` command line: --help everywhere, exit statuses, and eval from
// files against hand-computed values.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>

#include "tool_runner.h"
#include "viwid/client/curve_keys.h"
#include "viwid/io/curve_keys.h"
#include "viwid/tool/commands.h"
#include "viwid/tool/text.h"
#include "viwid/tool/tum.h"

namespace viwid::tool {
namespace {

using testing::Viwid;

TEST(Cli, EverySubcommandHasHelp) {
  for (const CommandInfo& c : Commands()) {
    ::testing::internal::CaptureStdout();
    EXPECT_EQ(Viwid({c.name, "--help"}), 0) << c.name;
    const std::string out = ::testing::internal::GetCapturedStdout();
    EXPECT_NE(out.find(std::string("usage: viwid ") + c.name), std::string::npos) << out;
  }
  EXPECT_EQ(Viwid({"--help"}), 0);
}

TEST(Cli, WrongUsageExitsWithTwoAndErrorsWithOne) {
  EXPECT_EQ(Viwid({}), 2);
  EXPECT_EQ(Viwid({"frobnicate"}), 2);
  EXPECT_EQ(Viwid({"eval", "--no-such-option"}), 2);
  EXPECT_EQ(Viwid({"eval", "--groundtruth", "x.tum"}), 2);
  EXPECT_EQ(Viwid({"replay", "r", "--fast", "--speed", "2"}), 2);
  EXPECT_EQ(Viwid({"eval", "--groundtruth", "/nonexistent.tum", "--estimate", "/nonexistent.tum"}),
            1);
  EXPECT_EQ(Viwid({"replay", "/nonexistent.viwidrec"}), 1);
  // No daemon at this endpoint: an error after the timeout, not a hang.
  EXPECT_EQ(Viwid({"status", "--endpoint", "ipc://" + ::testing::TempDir() + "/none.sock",
                   "--timeout-ms", "100"}),
            1);
}

TEST(Cli, NumbersOutOfRangeAreUsageErrorsNotWrappedOrSaturated) {
  const std::string d = ::testing::TempDir();
  // 2^32 + 1 APs once became 1 AP through the cast to int; 2^64 saturated.
  EXPECT_EQ(
      Viwid({"simulate", "--output", d + "/x.viwidrec", "--duration", "5", "--aps", "4294967297"}),
      2);
  EXPECT_EQ(Viwid({"simulate", "--output", d + "/x.viwidrec", "--duration", "5", "--seed",
                   "18446744073709551617"}),
            2);
  EXPECT_EQ(Viwid({"simulate", "--output", d + "/x.viwidrec", "--duration", "5", "--drift", "-1"}),
            2);
  EXPECT_EQ(Viwid({"import", "--odometry", d + "/o.tum", "--output", d + "/x.viwidrec",
                   "--csi-channel", "4294967332"}),
            2);
  EXPECT_EQ(Viwid({"replay", d + "/x.viwidrec", "--speed", "1e-300"}), 2);
  EXPECT_EQ(Viwid({"replay", d + "/x.viwidrec", "--fast", "--stall-timeout-ms", "-5"}), 2);
  EXPECT_EQ(Viwid({"eval", "--groundtruth", d + "/gt.tum", "--estimate", d + "/gt.tum",
                   "--rpe-delta", "1e300"}),
            2);
}

TEST(Cli, RunOnADamagedRecordingKeepsWhatCameBeforeAndExitsWithOne) {
  const std::string d = ::testing::TempDir() + "/viwid_cli_run_damaged";
  ASSERT_EQ(std::system(("rm -rf '" + d + "' && mkdir -p '" + d + "'").c_str()), 0);
  ASSERT_EQ(Viwid({"simulate", "--output", d + "/r.viwidrec", "--duration", "10"}), 0);
  std::string bytes = ReadFileText(d + "/r.viwidrec");
  bytes.resize(bytes.size() * 2 / 3);  // cut inside a record, as a killed writer leaves it
  WriteFileText(d + "/cut.viwidrec", bytes);
  EXPECT_EQ(Viwid({"run", d + "/cut.viwidrec", "--output", d + "/est.tum"}), 1);
  const Trajectory est = ReadTum(d + "/est.tum");
  const Trajectory odo = ReadTum(d + "/r.odometry.tum");
  // About two thirds of the odometry came before the cut, one pose each.
  EXPECT_GT(est.size(), odo.size() / 2);
  EXPECT_LT(est.size(), odo.size());
}

TEST(Cli, EvalFromFilesWithTheOdometryBaselineAndApsInJson) {
  const std::string d = ::testing::TempDir();
  WriteFileText(d + "/gt.tum",
                "0 0 0 0 0 0 0 1\n1 1 0 0 0 0 0 1\n2 2 0 0 0 0 0 1\n3 3 0 0 0 0 0 1\n");
  // Estimate: y errors 0, 0.1, 0.2, 0.3 (median 0.15); odometry: 0, 1, 2, 3 (median 1.5).
  WriteFileText(d + "/est.tum",
                "0 0 0 0 0 0 0 1\n1 1 0.1 0 0 0 0 1\n2 2 0.2 0 0 0 0 1\n3 3 0.3 0 0 0 0 1\n");
  WriteFileText(d + "/odo.tum",
                "0 0 0 0 0 0 0 1\n1 1 1 0 0 0 0 1\n2 2 2 0 0 0 0 1\n3 3 3 0 0 0 0 1\n");
  WriteFileText(d + "/apt.csv", "ap_id,x,y,z\na,1,1,2.5\n");
  WriteFileText(d + "/ape.csv", "ap_id,x,y,z\na,1,1.5,2.5\n");
  ::testing::internal::CaptureStdout();
  ASSERT_EQ(Viwid({"eval", "--groundtruth", d + "/gt.tum", "--estimate", d + "/est.tum",
                   "--odometry", d + "/odo.tum", "--aps-truth", d + "/apt.csv", "--aps",
                   d + "/ape.csv", "--json", d + "/e.json"}),
            0);
  const std::string table = ::testing::internal::GetCapturedStdout();
  EXPECT_NE(table.find("0.150        1.500"), std::string::npos) << table;
  const std::string json = ReadFileText(d + "/e.json");
  // estimate.unaligned.trans_xy_m.median = 0.15, odometry's = 1.5, AP error 0.5.
  EXPECT_NE(json.find("\"trans_xy_m\":{\"n\":4,\"mean\":0.15,\"rmse\""), std::string::npos) << json;
  EXPECT_NE(json.find("\"trans_xy_m\":{\"n\":4,\"mean\":1.5,\"rmse\""), std::string::npos) << json;
  EXPECT_NE(json.find("\"error_m\":0.5"), std::string::npos) << json;
}

TEST(Cli, KeygenWritesAPrivateKeyPairAndNeverOverwritesWithoutForce) {
  char tmpl[] = "/tmp/viwid-keygen-test-XXXXXX";
  ASSERT_NE(mkdtemp(tmpl), nullptr);
  const std::string dir = std::string(tmpl) + "/keys";
  ::testing::internal::CaptureStdout();
  ASSERT_EQ(Viwid({"keygen", "--output", dir, "--name", "robot"}), 0);
  const std::string out = ::testing::internal::GetCapturedStdout();
  struct stat st {};
  ASSERT_EQ(stat((dir + "/robot.secret").c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u);
  ASSERT_EQ(stat((dir + "/robot.key").c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0644u);
  // The pair belongs together, and the public key is what was printed.
  std::string pub, sec, error;
  ASSERT_TRUE(io::ReadCurveKeyFile(dir + "/robot.key", io::KeyFileKind::kPublic, &pub, &error));
  ASSERT_TRUE(io::ReadCurveKeyFile(dir + "/robot.secret", io::KeyFileKind::kSecret, &sec, &error));
  EXPECT_EQ(client::CurvePublicKey(sec), pub);
  EXPECT_NE(out.find("public key: " + pub), std::string::npos) << out;

  ::testing::internal::CaptureStderr();
  EXPECT_EQ(Viwid({"keygen", "--output", dir, "--name", "robot"}), 1);
  EXPECT_NE(::testing::internal::GetCapturedStderr().find("--force"), std::string::npos);
  std::string again;
  ASSERT_TRUE(io::ReadCurveKeyFile(dir + "/robot.key", io::KeyFileKind::kPublic, &again, &error));
  EXPECT_EQ(again, pub);
  ::testing::internal::CaptureStdout();
  EXPECT_EQ(Viwid({"keygen", "--output", dir, "--name", "robot", "--force"}), 0);
  ::testing::internal::GetCapturedStdout();
  ASSERT_TRUE(io::ReadCurveKeyFile(dir + "/robot.key", io::KeyFileKind::kPublic, &again, &error));
  EXPECT_NE(again, pub);

  ::testing::internal::CaptureStderr();
  EXPECT_EQ(Viwid({"keygen"}), 2);
  EXPECT_EQ(Viwid({"keygen", "--output", dir, "--name", "../up"}), 2);
  ::testing::internal::GetCapturedStderr();
  const std::string cmd = "rm -rf '" + std::string(tmpl) + "'";
  EXPECT_EQ(std::system(cmd.c_str()), 0);
}

}  // namespace
}  // namespace viwid::tool
