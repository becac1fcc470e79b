// The Debian package built by `cpack -G DEB` (the ctest fixture
// deploy.package.cpack builds it into <build>/deploy/package): control data,
// maintainer scripts that never enable or start the service, the files in
// their FHS places, an extracted tree whose programs run, and — as root on a
// machine where viwid is not installed — a real dpkg -i, -r and -P.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <regex>
#include <set>
#include <string>

#include "deploy_util.h"

namespace viwid::deploy_test {
namespace {

using std::chrono::seconds;

std::string Trim(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  return s;
}

std::string Architecture() { return Trim(RunCommand({"dpkg", "--print-architecture"}).output); }

std::string DebPath() {
  return BuildPaths::BinaryDir() + "/deploy/package/viwid_" VIWID_VERSION "_" + Architecture() +
         ".deb";
}

std::string Field(const std::string& deb, const std::string& name) {
  return Trim(RunCommand({"dpkg-deb", "-f", deb, name}).output);
}

// Paths of the package's files, "./usr/bin/viwidd" -> "/usr/bin/viwidd".
std::set<std::string> Contents(const std::string& deb) {
  std::set<std::string> paths;
  for (const std::string& line : SplitLines(RunCommand({"dpkg-deb", "-c", deb}).output)) {
    const size_t at = line.find(" ./");
    if (at == std::string::npos) continue;
    std::string p = line.substr(at + 2);
    const size_t arrow = p.find(" -> ");
    if (arrow != std::string::npos) p = p.substr(0, arrow);
    if (p.size() > 1 && p.back() == '/') p.pop_back();
    paths.insert(p);
  }
  return paths;
}

const char* const kRequiredFiles[] = {
    "/usr/bin/viwidd",
    "/usr/bin/viwid",
    "/usr/lib/systemd/system/viwidd.service",
    "/usr/lib/systemd/system/viwid-nexmon.service",
    "/etc/viwid/viwidd.textproto",
    "/usr/share/viwid/viwidd.textproto",
    "/usr/include/viwid/client/control.h",
    "/usr/include/viwid/v1/envelope.pb.h",
    "/usr/lib/python3/dist-packages/viwid/__init__.py",
    "/usr/lib/python3/dist-packages/viwid/v1/envelope_pb2.py",
    "/usr/share/doc/viwid/deployment.md",
    "/usr/share/viwid/view/index.html",
    "/usr/share/viwid/view/view.js",
    "/usr/share/viwid/view/view.css",
};

class Package : public ::testing::Test {
 protected:
  void SetUp() override {
    deb_ = DebPath();
    ASSERT_TRUE(Exists(deb_)) << deb_ << " is missing: the fixture test deploy.package.cpack "
                              << "builds it (ctest -L deploy runs it first)";
  }
  std::string deb_;
};

TEST_F(Package, ControlDataAndMaintainerScripts) {
  EXPECT_EQ(Field(deb_, "Package"), "viwid");
  EXPECT_EQ(Field(deb_, "Version"), VIWID_VERSION);
  EXPECT_EQ(Field(deb_, "Architecture"), Architecture());
  // dpkg-shlibdeps computed the libraries; adduser is for the postinst.
  const std::string depends = Field(deb_, "Depends");
  for (const char* dep : {"adduser", "libc6", "libzmq5", "libprotobuf", "libsystemd0",
                          "libgoogle-glog", "libfftw3"}) {
    EXPECT_NE(depends.find(dep), std::string::npos) << dep << " not in Depends: " << depends;
  }

  TempDir dir("deb-control");
  const std::string control = dir.path() + "/DEBIAN";
  ASSERT_EQ(RunCommand({"dpkg-deb", "-e", deb_, control}).exit_status, 0);
  EXPECT_EQ(ReadFile(control + "/conffiles"), "/etc/viwid/viwidd.textproto\n");
  // The unit ships disabled: no script enables or starts it. (postinst's
  // try-restart only restarts a viwidd that is already running, at upgrade.)
  static const std::regex starts(
      R"((systemctl|deb-systemd-invoke|deb-systemd-helper)[^\n]*\b(enable|start|restart|reenable|unmask)\b)");
  for (const char* script : {"postinst", "prerm", "postrm"}) {
    const std::string path = control + "/" + script;
    struct stat st {};
    ASSERT_EQ(stat(path.c_str(), &st), 0) << script;
    EXPECT_EQ(st.st_mode & 0777, 0755u) << script;
    EXPECT_EQ(RunCommand({"sh", "-n", path}).exit_status, 0) << script << " is not valid sh";
    for (const std::string& line : SplitLines(ReadFile(path))) {
      if (line.find("try-restart") != std::string::npos || line.find('#') == 0) continue;
      EXPECT_FALSE(std::regex_search(line, starts)) << script << ": " << line;
    }
  }
}

TEST_F(Package, FilesAreInTheirFhsPlaces) {
  const std::set<std::string> files = Contents(deb_);
  ASSERT_FALSE(files.empty());
  for (const char* f : kRequiredFiles) EXPECT_EQ(files.count(f), 1u) << f << " is not packaged";
  bool cmake_config = false;
  for (const std::string& f : files) {
    // /usr, and /etc/viwid for the configuration: nothing in /usr/local, no
    // enablement links, nothing of the build tree.
    const bool usr = f.rfind("/usr", 0) == 0 && f.rfind("/usr/local", 0) != 0;
    const bool etc = f == "/etc" || f.rfind("/etc/viwid", 0) == 0;
    EXPECT_TRUE(usr || etc) << f;
    EXPECT_EQ(f.find("/etc/systemd"), std::string::npos) << f;
    EXPECT_EQ(f.find(BuildPaths::BinaryDir()), std::string::npos) << f;
    cmake_config |=
        std::regex_search(f, std::regex(R"(^/usr/lib/.*cmake/viwid/viwidConfig\.cmake$)"));
  }
  EXPECT_TRUE(cmake_config) << "no viwidConfig.cmake under /usr/lib";
}

TEST_F(Package, ExtractedProgramsRunFromTheInstalledPaths) {
  TempDir root("deb-root");
  const std::string r = root.path();
  ASSERT_EQ(RunCommand({"dpkg-deb", "-x", deb_, r}).exit_status, 0);

  const CommandResult version = RunCommand({r + "/usr/bin/viwidd", "--version"});
  EXPECT_EQ(version.exit_status, 0) << version.output;
  EXPECT_NE(version.output.find(VIWID_VERSION), std::string::npos) << version.output;
  const CommandResult tool = RunCommand({r + "/usr/bin/viwid", "--version"});
  EXPECT_EQ(tool.exit_status, 0) << tool.output;

  const CommandResult config = RunCommand(
      {r + "/usr/bin/viwidd", "--config", r + "/etc/viwid/viwidd.textproto", "--print_config"});
  EXPECT_EQ(config.exit_status, 0) << config.output;

  // `viwid view` serves the packaged page (found beside the binary), not the source tree's.
  const CommandResult view =
      RunCommand({r + "/usr/bin/viwid", "view", "--duration", "0.2", "--listen", "127.0.0.1:0",
                  "--runtime-dir", r + "/run"});
  EXPECT_EQ(view.exit_status, 0) << view.output;
  EXPECT_NE(view.output.find("(page: " + r + "/usr/bin/../share/viwid/view)"), std::string::npos)
      << view.output;

  // For the /usr prefix the install-time rewrite leaves the unit as written.
  EXPECT_EQ(ReadFile(r + "/usr/lib/systemd/system/viwidd.service"), SourceUnit());
  EXPECT_EQ(ReadFile(r + "/etc/viwid/viwidd.textproto"),
            ReadFile(BuildPaths::SourceDir() + "/deploy/viwidd.textproto"));

  // The Python client imports from the packaged tree (Debian's python3).
  const CommandResult py = RunCommand(
      {"/usr/bin/python3", "-c", "import viwid, viwid.v1.envelope_pb2; print(viwid.__file__)"},
      seconds(60), {{"PYTHONPATH", r + "/usr/lib/python3/dist-packages"}});
  EXPECT_EQ(py.exit_status, 0) << py.output;
  EXPECT_NE(py.output.find(r), std::string::npos) << py.output;
}

// --- a real installation --------------------------------------------------

bool PackageKnownToDpkg() {
  const CommandResult r = RunCommand({"dpkg-query", "-W", "-f=${db:Status-Status}", "viwid"});
  return r.exit_status == 0 && !Trim(r.output).empty() && Trim(r.output) != "not-installed";
}

std::string DpkgStatus() {
  return Trim(RunCommand({"dpkg-query", "-W", "-f=${db:Status-Status}", "viwid"}).output);
}

bool Getent(const char* db, const char* name) {
  return RunCommand({"getent", db, name}).exit_status == 0;
}

// Why a real dpkg -i must not run here, or "" when it may: it needs root and
// must never touch an existing viwid installation (a developer's machine);
// VIWID_TEST_NO_DPKG=1 opts out. The CI machine is a throwaway where tests run
// as root.
std::string WhyNotInstall() {
  if (geteuid() != 0) return "not root";
  const char* opt_out = std::getenv("VIWID_TEST_NO_DPKG");
  if (opt_out != nullptr && std::string(opt_out) == "1") return "VIWID_TEST_NO_DPKG=1";
  if (RunCommand({"dpkg", "--version"}).exit_status != 0) return "no usable dpkg";
  if (PackageKnownToDpkg())
    return "a viwid package is already known to dpkg (" + DpkgStatus() + ")";
  for (const char* p : {"/usr/bin/viwidd", "/usr/bin/viwid", "/etc/viwid",
                        "/usr/lib/systemd/system/viwidd.service"}) {
    if (Exists(p)) return std::string(p) + " exists (an installation outside dpkg)";
  }
  return "";
}

// Purges the package if a step failed half-way, and removes the system user
// and group if this test's installation created them.
class InstallationGuard {
 public:
  InstallationGuard()
      : had_user_(Getent("passwd", "viwid")), had_group_(Getent("group", "viwid")) {}
  ~InstallationGuard() {
    if (PackageKnownToDpkg()) RunCommand({"dpkg", "--purge", "viwid"}, seconds(120));
    if (!had_user_ && Getent("passwd", "viwid")) RunCommand({"deluser", "--system", "viwid"});
    if (!had_group_ && Getent("group", "viwid")) RunCommand({"delgroup", "--system", "viwid"});
  }

 private:
  bool had_user_, had_group_;
};

TEST_F(Package, DpkgInstallsDisabledAndRemovesCleanly) {
  const std::string why_not = WhyNotInstall();
  if (!why_not.empty()) GTEST_SKIP() << "real dpkg -i skipped: " << why_not;
  InstallationGuard guard;

  const CommandResult install = RunCommand({"dpkg", "-i", deb_}, seconds(180));
  ASSERT_EQ(install.exit_status, 0) << install.output;
  EXPECT_EQ(DpkgStatus(), "installed");
  for (const char* f : kRequiredFiles) EXPECT_TRUE(Exists(f)) << f << " not installed";

  const CommandResult version = RunCommand({"/usr/bin/viwidd", "--version"});
  EXPECT_EQ(version.exit_status, 0) << version.output;
  EXPECT_NE(version.output.find(VIWID_VERSION), std::string::npos) << version.output;
  EXPECT_EQ(
      RunCommand({"/usr/bin/viwidd", "--config", "/etc/viwid/viwidd.textproto", "--print_config"})
          .exit_status,
      0);

  // Installed, not enabled, not started; the postinst made the system user.
  EXPECT_FALSE(Exists("/etc/systemd/system/multi-user.target.wants/viwidd.service"));
  if (RunCommand({"systemctl", "--version"}).exit_status == 0) {
    EXPECT_EQ(Trim(RunCommand({"systemctl", "is-enabled", "viwidd.service"}).output), "disabled");
  }
  EXPECT_TRUE(Getent("passwd", "viwid"));
  EXPECT_TRUE(Getent("group", "viwid"));

  // An administrator's edit of the conffile survives dpkg -r, not -P.
  const std::string config = "/etc/viwid/viwidd.textproto";
  const std::string edited = ReadFile(config) + "# local edit\n";
  ASSERT_TRUE(WriteFile(config, edited));

  const CommandResult remove = RunCommand({"dpkg", "-r", "viwid"}, seconds(180));
  ASSERT_EQ(remove.exit_status, 0) << remove.output;
  EXPECT_EQ(DpkgStatus(), "config-files");
  for (const char* f : kRequiredFiles) {
    if (std::string(f) == config) continue;
    EXPECT_FALSE(Exists(f)) << f << " left after dpkg -r";
  }
  EXPECT_EQ(ReadFile(config), edited);

  const CommandResult purge = RunCommand({"dpkg", "-P", "viwid"}, seconds(180));
  ASSERT_EQ(purge.exit_status, 0) << purge.output;
  EXPECT_FALSE(PackageKnownToDpkg()) << DpkgStatus();
  EXPECT_FALSE(Exists(config));
  EXPECT_FALSE(Exists("/etc/viwid"));
  EXPECT_FALSE(Exists("/usr/share/viwid"));
  EXPECT_FALSE(Exists("/usr/lib/python3/dist-packages/viwid"));
}

}  // namespace
}  // namespace viwid::deploy_test
