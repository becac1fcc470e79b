// `cmake --install` of the runtime component (DESTDIR into a temporary
// directory): the unit and the configuration land where the prefix says
// (/usr -> /etc, /opt/x -> /etc/opt/x, else <prefix>/etc), the unit's
// ExecStart= and --config name the installed files (the nexmon bridge's unit
// too), the installed daemon
// accepts the installed configuration, and an administrator's configuration
// survives a reinstall.
#include <gtest/gtest.h>

#include <string>

#include "deploy_util.h"

namespace viwid::deploy_test {
namespace {

using std::chrono::seconds;

CommandResult Install(const std::string& destdir, const std::string& prefix) {
  return RunCommand({VIWID_CMAKE_COMMAND, "--install", BuildPaths::BinaryDir(), "--prefix", prefix,
                     "--component", "runtime"},
                    seconds(120), {{"DESTDIR", destdir}});
}

struct Case {
  std::string prefix, sysconfdir;
};

TEST(Install, UnitAndConfigurationFollowThePrefix) {
  for (const Case& c : {Case{"/usr", "/etc"}, Case{"/usr/local", "/usr/local/etc"},
                        Case{"/opt/viwid", "/etc/opt/viwid"}}) {
    SCOPED_TRACE(c.prefix);
    TempDir dest("install");
    const CommandResult r = Install(dest.path(), c.prefix);
    ASSERT_EQ(r.exit_status, 0) << r.output;
    const std::string root = dest.path();
    const std::string unit = ReadFile(root + c.prefix + "/lib/systemd/system/viwidd.service");
    ASSERT_FALSE(unit.empty()) << r.output;
    const std::string config = c.sysconfdir + "/viwid/viwidd.textproto";
    EXPECT_TRUE(Exists(root + config)) << r.output;
    EXPECT_TRUE(Exists(root + c.prefix + "/bin/viwidd"));
    EXPECT_TRUE(Exists(root + c.prefix + "/share/viwid/viwidd.textproto"));
    EXPECT_TRUE(Exists(root + c.prefix + "/share/doc/viwid/deployment.md"));
    EXPECT_TRUE(Exists(root + c.prefix + "/share/viwid/view/index.html"));
    bool exec_start = false;
    for (const auto& [key, value] : UnitSettings(unit)) {
      if (key != "ExecStart") continue;
      exec_start = true;
      EXPECT_EQ(value, c.prefix + "/bin/viwidd --config " + config);
    }
    EXPECT_TRUE(exec_start);
    // The nexmon bridge's unit beside it runs the installed tool.
    const std::string bridge =
        ReadFile(root + c.prefix + "/lib/systemd/system/viwid-nexmon.service");
    bool bridge_exec = false;
    for (const auto& [key, value] : UnitSettings(bridge)) {
      if (key != "ExecStart") continue;
      bridge_exec = true;
      EXPECT_EQ(value.rfind(c.prefix + "/bin/viwid nexmon ", 0), 0u) << value;
    }
    EXPECT_TRUE(bridge_exec) << r.output;
    // The installed daemon accepts the installed configuration.
    const CommandResult check =
        RunCommand({root + c.prefix + "/bin/viwidd", "--config", root + config, "--print_config"});
    EXPECT_EQ(check.exit_status, 0) << check.output;
  }
}

TEST(Install, AnExistingConfigurationIsKept) {
  TempDir dest("install-keep");
  ASSERT_EQ(Install(dest.path(), "/usr").exit_status, 0);
  const std::string config = dest.path() + "/etc/viwid/viwidd.textproto";
  const std::string edited = "estimator { window_s: 30 }\n";
  ASSERT_TRUE(WriteFile(config, edited));
  const CommandResult again = Install(dest.path(), "/usr");
  ASSERT_EQ(again.exit_status, 0) << again.output;
  EXPECT_EQ(ReadFile(config), edited);
  EXPECT_NE(again.output.find("Keeping: " + config), std::string::npos) << again.output;
  // The pristine default is still installed beside it.
  EXPECT_EQ(ReadFile(dest.path() + "/usr/share/viwid/viwidd.textproto"),
            ReadFile(BuildPaths::SourceDir() + "/deploy/viwidd.textproto"));
}

}  // namespace
}  // namespace viwid::deploy_test
