// When viwidd refuses to start for security reasons, and that it says why:
// a remote TCP endpoint without CurveZMQ keys (unless allow_insecure_remote,
// which starts with a WARNING), and every kind of unusable key material.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <fstream>

#include "daemon_harness.h"
#include "viwid/client/curve_keys.h"
#include "viwid/io/curve_keys.h"

namespace viwid::daemon::testing {
namespace {

class CurveStart : public ::testing::Test {
 protected:
  void SetUp() override {
    // A wildcard endpoint: remote by the rule. Refused before binding unless
    // allow_insecure_remote or keys are set.
    remote_input_ = "tcp://0.0.0.0:" + std::to_string(FreePort());
    keys_ = d_.dir() + "/keys";
    clients_ = keys_ + "/clients";
    const client::CurveKeyPair server = client::GenerateCurveKeyPair();
    const client::CurveKeyPair base = client::GenerateCurveKeyPair();
    std::vector<std::string> written;
    std::string error;
    ASSERT_TRUE(io::WriteCurveKeyPair(keys_, "server", server.public_key, server.secret_key, false,
                                      &written, &error))
        << error;
    ASSERT_TRUE(io::WriteCurveKeyPair(clients_, "base", base.public_key, base.secret_key, false,
                                      &written, &error))
        << error;
  }

  // Runs viwidd to completion with this configuration (an error exits at
  // once); returns its exit status and output.
  int Run(const std::string& config, std::string* output) {
    const std::string path = d_.dir() + "/run.textproto";
    std::ofstream(path) << config;
    return DaemonProcess::RunToCompletion(
        {"--config=" + path, "--runtime_dir=" + d_.runtime_dir(), "--state_dir=" + d_.state_dir()},
        output);
  }
  std::string Keys(const std::string& secret, const std::string& clients) const {
    return "curve_secret_key_file: \"" + secret + "\" curve_allowed_clients_dir: \"" + clients +
           "\"";
  }
  std::string RemoteWith(const std::string& keys) const {
    return std::string("endpoints { input: \"") + remote_input_ + "\" " + keys + " }";
  }
  void ExpectRefused(const std::string& config, const std::string& reason) {
    std::string out;
    EXPECT_EQ(Run(config, &out), 1) << config << "\n" << out;
    EXPECT_NE(out.find(reason), std::string::npos) << config << "\n" << out;
  }

  DaemonProcess d_;
  std::string remote_input_, keys_, clients_;
};

TEST_F(CurveStart, RemoteTcpWithoutKeysIsRefused) {
  ExpectRefused(RemoteWith(""), "refusing to bind '" + remote_input_ + "'");
  ExpectRefused(RemoteWith(""), "CurveZMQ");
  // The command line is no way around it.
  std::string out;
  EXPECT_EQ(DaemonProcess::RunToCompletion(
                {"--runtime_dir=" + d_.runtime_dir(), "--state_dir=" + d_.state_dir(),
                 "--publish=tcp://*:" + std::to_string(FreePort())},
                &out),
            1);
  EXPECT_NE(out.find("CurveZMQ"), std::string::npos) << out;
}

TEST_F(CurveStart, AllowInsecureRemoteStartsWithAWarning) {
  d_.SetConfig(RemoteWith("allow_insecure_remote: true"));
  std::string error;
  ASSERT_TRUE(d_.Start(&error)) << error;
  const std::string log = d_.Log();
  // glog's WARNING lines start with 'W'.
  const auto at = log.find("INSECURE: binding '" + remote_input_ + "'");
  ASSERT_NE(at, std::string::npos) << log;
  EXPECT_EQ(log[log.rfind('\n', at) + 1], 'W') << log;
  EXPECT_EQ(d_.Terminate(std::chrono::seconds(10)), 0);
}

TEST_F(CurveStart, RemoteTcpWithKeysStarts) {
  d_.SetConfig(RemoteWith(Keys(keys_ + "/server.secret", clients_)));
  std::string error;
  ASSERT_TRUE(d_.Start(&error)) << error;  // control stays on ipc: the harness's probe works
  EXPECT_NE(d_.Log().find("CurveZMQ on every tcp:// endpoint"), std::string::npos);
  EXPECT_EQ(d_.Log().find("INSECURE"), std::string::npos);
  EXPECT_EQ(d_.Terminate(std::chrono::seconds(10)), 0);
}

TEST_F(CurveStart, UnusableSecretKeyFilesAreRefused) {
  const std::string secret = keys_ + "/server.secret";
  ASSERT_EQ(::chmod(secret.c_str(), 0640), 0);
  ExpectRefused(RemoteWith(Keys(secret, clients_)), "accessible by group or other (mode 0640)");
  ASSERT_EQ(::chmod(secret.c_str(), 0604), 0);
  ExpectRefused(RemoteWith(Keys(secret, clients_)), "chmod 600");
  ExpectRefused(RemoteWith(Keys(keys_ + "/missing.secret", clients_)), "No such file");
  const std::string garbage = keys_ + "/garbage.secret";
  std::ofstream(garbage) << "not a key\n";
  ASSERT_EQ(::chmod(garbage.c_str(), 0600), 0);
  ExpectRefused(RemoteWith(Keys(garbage, clients_)), "is not a CurveZMQ key");
  // Keys configured means CURVE on loopback TCP as well: the same checks apply.
  ExpectRefused("endpoints { control: \"tcp://127.0.0.1:" + std::to_string(FreePort()) + "\" " +
                    Keys(garbage, clients_) + " }",
                "is not a CurveZMQ key");
}

TEST_F(CurveStart, UnusableAllowedClientDirectoriesAreRefused) {
  const std::string secret = keys_ + "/server.secret";
  const std::string empty = d_.dir() + "/empty";
  ASSERT_EQ(::mkdir(empty.c_str(), 0755), 0);
  ExpectRefused(RemoteWith(Keys(secret, empty)), "holds no *.key file");
  ExpectRefused(RemoteWith(Keys(secret, d_.dir() + "/none")), "No such file");
  ASSERT_EQ(::chmod(clients_.c_str(), 0777), 0);
  ExpectRefused(RemoteWith(Keys(secret, clients_)), "writable by group or other");
  ASSERT_EQ(::chmod(clients_.c_str(), 0755), 0);
  std::ofstream(clients_ + "/broken.key") << "garbage\n";
  ExpectRefused(RemoteWith(Keys(secret, clients_)), "broken.key");
  // Half a configuration is a configuration error.
  ExpectRefused(RemoteWith("curve_secret_key_file: \"" + secret + "\""), "must be set together");
}

}  // namespace
}  // namespace viwid::daemon::testing
