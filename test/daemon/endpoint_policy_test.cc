#include "viwid/daemon/endpoint_policy.h"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>
#include <string>

namespace viwid::daemon {
namespace {

EndpointSecurity Security(bool curve, bool allow_insecure_remote) {
  EndpointSecurity s;
  s.curve = curve;
  s.allow_insecure_remote = allow_insecure_remote;
  return s;
}

constexpr const char* kLocal[] = {"ipc:///tmp/x.sock", "inproc://a", "tcp://127.0.0.1:5555",
                                  "tcp://localhost:5555", "tcp://[::1]:5555"};
constexpr const char* kRemote[] = {"tcp://*:5555", "tcp://0.0.0.0:5555", "tcp://eth0:5555",
                                   "tcp://192.168.1.2:5555"};

TEST(EndpointPolicy, LocalEndpointsAreAllowedPlainWithoutKeys) {
  BindPlan plan;
  std::string error;
  for (const char* ep : kLocal) {
    EXPECT_TRUE(CheckBindPolicy(ep, Security(false, false), &plan, &error)) << ep << ": " << error;
    EXPECT_TRUE(plan.warning.empty()) << ep;
    EXPECT_FALSE(plan.curve_server) << ep;
  }
}

TEST(EndpointPolicy, RemoteTcpRefusedUnlessInsecureAllowed) {
  BindPlan plan;
  std::string error;
  for (const char* ep : kRemote) {
    EXPECT_FALSE(CheckBindPolicy(ep, Security(false, false), &plan, &error)) << ep;
    EXPECT_NE(error.find("CurveZMQ"), std::string::npos) << error;
    EXPECT_NE(error.find("allow_insecure_remote"), std::string::npos) << error;
    EXPECT_TRUE(CheckBindPolicy(ep, Security(false, true), &plan, &error)) << ep;
    EXPECT_NE(plan.warning.find("INSECURE"), std::string::npos);
    EXPECT_FALSE(plan.curve_server);
  }
}

TEST(EndpointPolicy, KeysConfiguredMeansCurveOnEveryTcpEndpoint) {
  BindPlan plan;
  std::string error;
  for (bool insecure : {false, true}) {
    for (const char* ep : kRemote) {
      EXPECT_TRUE(CheckBindPolicy(ep, Security(true, insecure), &plan, &error)) << ep << error;
      EXPECT_TRUE(plan.curve_server) << ep;
      EXPECT_TRUE(plan.warning.empty()) << ep;
    }
  }
  for (const char* ep : {"tcp://127.0.0.1:5555", "tcp://localhost:5555", "tcp://[::1]:5555"}) {
    EXPECT_TRUE(CheckBindPolicy(ep, Security(true, false), &plan, &error)) << ep;
    EXPECT_TRUE(plan.curve_server) << ep;
  }
  // ipc and inproc stay plain: the file system and the process guard them.
  for (const char* ep : {"ipc:///tmp/x.sock", "inproc://a"}) {
    EXPECT_TRUE(CheckBindPolicy(ep, Security(true, false), &plan, &error)) << ep;
    EXPECT_FALSE(plan.curve_server) << ep;
  }
}

TEST(EndpointPolicy, OtherTransportsRefused) {
  BindPlan plan;
  std::string error;
  EXPECT_FALSE(CheckBindPolicy("pgm://eth0;239.1.1.1:5555", Security(true, true), &plan, &error));
  EXPECT_FALSE(CheckBindPolicy("garbage", Security(false, true), &plan, &error));
}

TEST(EndpointPolicy, IpcDirectoryCreatedPrivate) {
  char tmpl[] = "/tmp/viwid-ep-test-XXXXXX";
  ASSERT_NE(mkdtemp(tmpl), nullptr);
  const std::string dir = std::string(tmpl) + "/a/b";
  std::string error;
  ASSERT_TRUE(PrepareIpcEndpoint("ipc://" + dir + "/input.sock", &error)) << error;
  struct stat st {};
  ASSERT_EQ(stat(dir.c_str(), &st), 0);
  EXPECT_TRUE(S_ISDIR(st.st_mode));
  EXPECT_EQ(st.st_mode & 0777, 0700u);
  EXPECT_FALSE(PrepareIpcEndpoint("ipc://" + std::string(200, 'x'), &error));
  EXPECT_NE(error.find("longer"), std::string::npos);
  EXPECT_TRUE(PrepareIpcEndpoint("tcp://127.0.0.1:1", &error));
  rmdir(dir.c_str());
  rmdir((std::string(tmpl) + "/a").c_str());
  rmdir(tmpl);
}

}  // namespace
}  // namespace viwid::daemon
