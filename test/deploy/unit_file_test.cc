// deploy/viwidd.service: `systemd-analyze verify` accepts it and
// `systemd-analyze security --offline=yes` rates it 2.0 or lower (the
// issue's bar), and the settings the daemon's behaviour depends on are there.
// deploy/viwid-nexmon.service (the nexmon_csi bridge) is verified too, and
// reaches viwidd's sockets as viwidd's user.
#include <gtest/gtest.h>

#include <regex>
#include <set>
#include <string>

#include "deploy_util.h"

namespace viwid::deploy_test {
namespace {

std::string Analyze() {
  const std::string a = BuildPaths::SystemdAnalyze();
  return a.empty() ? "systemd-analyze" : a;
}

// verify checks that ExecStart='s binary exists, so it runs on a copy whose
// paths point at the build; it exits 0 even for unknown keys and bad values
// (it only warns), so any line naming the unit counts as a failure.
void ExpectVerifies(const std::string& unit_text, const std::string& what,
                    const std::string& unit_name = "viwidd.service") {
  TempDir dir("unit");
  std::string text = unit_text;
  for (const auto& [from, to] :
       {std::pair<std::string, std::string>{"/usr/bin/viwidd", BuildPaths::Viwidd()},
        {"/usr/bin/viwid nexmon", BuildPaths::ViwidTool() + " nexmon"},
        {"/etc/viwid/viwidd.textproto", BuildPaths::SourceDir() + "/deploy/viwidd.textproto"}}) {
    for (size_t at = text.find(from); at != std::string::npos; at = text.find(from, at + 1)) {
      text.replace(at, from.size(), to);
    }
  }
  const std::string path = dir.path() + "/" + unit_name;
  ASSERT_TRUE(WriteFile(path, text));
  const CommandResult r =
      RunCommand({Analyze(), "verify", "--man=no", path}, std::chrono::seconds(60));
  EXPECT_EQ(r.exit_status, 0) << what << ":\n" << r.output;
  for (const std::string& line : SplitLines(r.output)) {
    EXPECT_EQ(line.find(unit_name), std::string::npos) << what << ": " << line;
  }
}

std::string NexmonUnit() {
  return ReadFile(BuildPaths::SourceDir() + "/deploy/viwid-nexmon.service");
}

// "→ Overall exposure level for viwidd.service: 0.9 SAFE 😀" -> 0.9
double Exposure(const std::string& unit_path, std::string* output) {
  const CommandResult r = RunCommand(
      {Analyze(), "security", "--offline=yes", "--no-pager", unit_path}, std::chrono::seconds(60));
  *output = r.output;
  std::smatch m;
  static const std::regex level(R"(Overall exposure level for [^:]+: ([0-9]+\.[0-9]+))");
  if (!std::regex_search(r.output, m, level)) return -1;
  return std::stod(m[1]);
}

TEST(UnitFile, SystemdAnalyzeVerifyPasses) {
  ExpectVerifies(SourceUnit(), "deploy/viwidd.service");
}

TEST(UnitFile, VerifyReportsAMistake) {
  // The check above can fail: the same unit with a typo is reported.
  std::string text = SourceUnit();
  const size_t at = text.find("ProtectSystem=strict");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 20, "ProtectSystem=strickt");
  TempDir dir("unit-bad");
  const std::string path = dir.path() + "/viwidd.service";
  ASSERT_TRUE(WriteFile(path, text));
  const CommandResult r = RunCommand({Analyze(), "verify", "--man=no", path});
  EXPECT_NE(r.output.find("strickt"), std::string::npos) << r.output;
}

TEST(UnitFile, OfflineSecurityExposureIsAtMostTwo) {
  std::string output;
  const double exposure = Exposure(BuildPaths::SourceDir() + "/deploy/viwidd.service", &output);
  ASSERT_GE(exposure, 0) << "no exposure level in:\n" << output;
  EXPECT_LE(exposure, 2.0) << output;
  std::cout << "systemd-analyze security --offline=yes: exposure " << exposure << "\n";
}

TEST(UnitFile, DeclaresWhatTheDaemonReliesOn) {
  std::multiset<std::string> settings;
  for (const auto& [key, value] : UnitSettings(SourceUnit())) settings.insert(key + "=" + value);
  // Readiness and watchdog come from the daemon (sd_notify), so the unit must
  // ask for them; the directories become $RUNTIME_DIRECTORY/$STATE_DIRECTORY,
  // which viwidd uses for its sockets and its map.
  for (const char* required :
       {"Type=notify", "NotifyAccess=main", "Restart=on-failure", "DynamicUser=yes",
        "StateDirectory=viwid", "RuntimeDirectory=viwid", "ProtectSystem=strict",
        "NoNewPrivileges=yes", "CapabilityBoundingSet=", "MemoryDenyWriteExecute=yes",
        "SystemCallFilter=@system-service", "IPAddressDeny=any", "WantedBy=multi-user.target"}) {
    EXPECT_EQ(settings.count(required), 1u) << required;
  }
  bool watchdog = false, start_limit = false;
  for (const auto& s : settings) {
    watchdog |= s.rfind("WatchdogSec=", 0) == 0;
    start_limit |= s.rfind("StartLimitBurst=", 0) == 0;
  }
  EXPECT_TRUE(watchdog);
  EXPECT_TRUE(start_limit);
  // SIGHUP does not reload the configuration (daemon/src/main.cc logs and
  // ignores it), so a reload verb would be a lie.
  for (const auto& s : settings) EXPECT_NE(s.rfind("ExecReload=", 0), 0u) << s;
}

TEST(NexmonUnitFile, SystemdAnalyzeVerifyPasses) {
  ExpectVerifies(NexmonUnit(), "deploy/viwid-nexmon.service", "viwid-nexmon.service");
}

TEST(NexmonUnitFile, OfflineSecurityExposure) {
  std::string output;
  const double exposure =
      Exposure(BuildPaths::SourceDir() + "/deploy/viwid-nexmon.service", &output);
  ASSERT_GE(exposure, 0) << "no exposure level in:\n" << output;
  // viwidd's bar, although the bridge must receive from the network (no
  // IPAddressDeny=, see the unit's comment): 1.2 against viwidd's 1.1.
  EXPECT_LE(exposure, 2.0) << output;
  std::cout << "viwid-nexmon: systemd-analyze security --offline=yes: exposure " << exposure
            << "\n";
}

TEST(NexmonUnitFile, RunsTheBridgeAsViwiddsUserOnItsSockets) {
  std::multiset<std::string> settings;
  for (const auto& [key, value] : UnitSettings(NexmonUnit())) settings.insert(key + "=" + value);
  std::multiset<std::string> daemon;
  for (const auto& [key, value] : UnitSettings(SourceUnit())) daemon.insert(key + "=" + value);
  for (const char* same : {"User=viwid", "Group=viwid", "DynamicUser=yes"}) {
    EXPECT_EQ(settings.count(same), 1u) << same;
    EXPECT_EQ(daemon.count(same), 1u) << same;
  }
  // --runtime-dir /run/viwid is viwidd's RuntimeDirectory=viwid.
  EXPECT_EQ(daemon.count("RuntimeDirectory=viwid"), 1u);
  const std::vector<std::string> argv = ExecStartArgv(NexmonUnit());
  ASSERT_GE(argv.size(), 4u);
  EXPECT_EQ(argv[0], "/usr/bin/viwid");
  EXPECT_EQ(argv[1], "nexmon");
  EXPECT_EQ(argv[2], "--runtime-dir");
  EXPECT_EQ(argv[3], "/run/viwid");
  for (const char* required : {"Restart=on-failure", "Wants=viwidd.service",
                               "After=viwidd.service network.target", "NoNewPrivileges=yes",
                               "CapabilityBoundingSet=", "WantedBy=multi-user.target"}) {
    EXPECT_EQ(settings.count(required), 1u) << required;
  }
}

}  // namespace
}  // namespace viwid::deploy_test
