// Runtime/state directory rules and the loopback classification of endpoints.
#include "viwid/io/paths.h"

#include <gtest/gtest.h>

namespace viwid::io {
namespace {

PathEnvironment Env() {
  PathEnvironment env;
  env.runtime_directory = "/run/viwid";
  env.xdg_runtime_dir = "/run/user/1000";
  env.state_directory = "/var/lib/viwid";
  env.home = "/home/robot";
  env.uid = 1000;
  return env;
}

TEST(PathsTest, RuntimeDirPrecedence) {
  v1::EndpointConfig config;
  PathEnvironment env = Env();
  config.set_runtime_dir("/srv/sock");
  EXPECT_EQ(ResolveRuntimeDir(config, env), "/srv/sock");
  config.clear_runtime_dir();
  EXPECT_EQ(ResolveRuntimeDir(config, env), "/run/viwid");
  env.runtime_directory = "/run/a:/run/b";  // systemd with two RuntimeDirectory= entries
  EXPECT_EQ(ResolveRuntimeDir(config, env), "/run/a");
  env.runtime_directory.clear();
  EXPECT_EQ(ResolveRuntimeDir(config, env), "/run/user/1000/viwid");
  env.xdg_runtime_dir.clear();
  EXPECT_EQ(ResolveRuntimeDir(config, env), "/tmp/viwid-1000");
}

TEST(PathsTest, EmptyEndpointsBecomeIpcSockets) {
  v1::EndpointConfig config;
  config.set_control("tcp://127.0.0.1:7000");
  const ResolvedEndpoints r = ResolveEndpoints(config, Env());
  EXPECT_EQ(r.runtime_dir, "/run/viwid");
  EXPECT_EQ(r.input, "ipc:///run/viwid/input.sock");
  EXPECT_EQ(r.publish, "ipc:///run/viwid/publish.sock");
  EXPECT_EQ(r.control, "tcp://127.0.0.1:7000");
}

TEST(PathsTest, ProcessEnvironment) {
  setenv("RUNTIME_DIRECTORY", "/run/from-env:/run/other", 1);
  const ResolvedEndpoints r = ResolveEndpoints(v1::EndpointConfig());
  EXPECT_EQ(r.input, "ipc:///run/from-env/input.sock");
  unsetenv("RUNTIME_DIRECTORY");
  setenv("XDG_RUNTIME_DIR", "/run/user/42", 1);
  EXPECT_EQ(ResolveEndpoints(v1::EndpointConfig()).runtime_dir, "/run/user/42/viwid");
}

TEST(PathsTest, StateDirPrecedence) {
  v1::PersistenceConfig config;
  PathEnvironment env = Env();
  config.set_state_dir("/data/viwid");
  EXPECT_EQ(ResolveStateDir(config, env), "/data/viwid");
  config.clear_state_dir();
  EXPECT_EQ(ResolveStateDir(config, env), "/var/lib/viwid");
  env.state_directory.clear();
  EXPECT_EQ(ResolveStateDir(config, env), "/home/robot/.local/state/viwid");
  env.home.clear();
  EXPECT_EQ(ResolveStateDir(config, env), "/tmp/viwid-1000/state");
}

TEST(PathsTest, LocalEndpoints) {
  for (const char* e :
       {"ipc:///run/viwid/input.sock", "inproc://x", "tcp://127.0.0.1:5555", "tcp://127.1.2.3:1",
        "tcp://localhost:5555", "tcp://LOCALHOST:1", "tcp://[::1]:5555", "tcp://127.0.0.1"}) {
    EXPECT_TRUE(IsLocalEndpoint(e)) << e;
  }
  for (const char* e : {"tcp://*:5555",
                        "tcp://0.0.0.0:5555",
                        "tcp://192.168.1.2:5555",
                        "tcp://eth0:5555",
                        "tcp://lo:5555",
                        "tcp://127.0.0.1.example.com:5555",
                        "tcp://localhost.example.com:1",
                        "tcp://127.1:5555",
                        "tcp://127.0.0.256:1",
                        "tcp://127.0.0.:1",
                        "tcp://[::]:5555",
                        "tcp://[::1",
                        "tcp://[::1]x",
                        "tcp://192.168.1.2;127.0.0.1:5555",
                        "udp://127.0.0.1:1",
                        "ws://localhost:1",
                        "pgm://127.0.0.1:1",
                        "",
                        "tcp://",
                        "127.0.0.1:5555"}) {
    EXPECT_FALSE(IsLocalEndpoint(e)) << e;
  }
}

}  // namespace
}  // namespace viwid::io
