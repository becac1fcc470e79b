#include "viwid/daemon/endpoint_policy.h"

#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>
#include <string>

#include <gtest/gtest.h>

namespace viwid::daemon {
namespace {

TEST(EndpointPolicy, LocalEndpointsAreAllowed) {
  std::string warning, error;
  for (const char* ep : {"ipc:///tmp/x.sock", "inproc://a", "tcp://127.0.0.1:5555",
                         "tcp://localhost:5555", "tcp://[::1]:5555"}) {
    EXPECT_TRUE(CheckBindPolicy(ep, false, &warning, &error)) << ep << ": " << error;
    EXPECT_TRUE(warning.empty()) << ep;
  }
}

TEST(EndpointPolicy, RemoteTcpRefusedUnlessInsecureAllowed) {
  std::string warning, error;
  for (const char* ep : {"tcp://*:5555", "tcp://0.0.0.0:5555", "tcp://eth0:5555",
                         "tcp://192.168.1.2:5555"}) {
    EXPECT_FALSE(CheckBindPolicy(ep, false, &warning, &error)) << ep;
    EXPECT_NE(error.find("CurveZMQ"), std::string::npos) << error;
    EXPECT_TRUE(CheckBindPolicy(ep, true, &warning, &error)) << ep;
    EXPECT_NE(warning.find("INSECURE"), std::string::npos);
  }
}

TEST(EndpointPolicy, OtherTransportsRefused) {
  std::string warning, error;
  EXPECT_FALSE(CheckBindPolicy("pgm://eth0;239.1.1.1:5555", true, &warning, &error));
  EXPECT_FALSE(CheckBindPolicy("garbage", true, &warning, &error));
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
