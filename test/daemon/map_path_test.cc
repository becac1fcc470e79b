// save_map / load_map paths (map_path.h): each refusal with its reason, and
// the allowed cases, on a real directory tree with symlinks.
#include "viwid/daemon/map_path.h"

#include <gtest/gtest.h>
#include <stdlib.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

namespace viwid::daemon {
namespace {

namespace fs = std::filesystem;

class MapPath : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/viwid-map-path-XXXXXX";
    ASSERT_NE(mkdtemp(tmpl), nullptr);
    root_ = tmpl;
    state_ = root_ + "/state";
    fs::create_directories(state_ + "/sub");
    fs::create_directories(root_ + "/maps");
    fs::create_directories(root_ + "/elsewhere");
    std::ofstream(root_ + "/elsewhere/secret.map") << "x";
    rules_.state_dir = state_;
  }
  void TearDown() override {
    std::error_code ec;
    if (!root_.empty()) fs::remove_all(root_, ec);
  }

  // The resolved path, or "refused:<reason>" (the message must name the
  // request).
  std::string Resolve(const std::string& requested) {
    std::string path;
    MapPathRefusal refusal;
    if (ResolveMapPath(requested, rules_, &path, &refusal)) return path;
    EXPECT_NE(refusal.message.find("map path '" + requested.substr(0, 200)), std::string::npos)
        << refusal.message;
    last_message_ = refusal.message;
    return "refused:" + refusal.reason;
  }

  std::string root_, state_, last_message_;
  MapPathRules rules_;
};

TEST_F(MapPath, NamesResolveInsideTheStateDirectory) {
  EXPECT_EQ(Resolve(""), state_ + "/ap_map.bin");
  EXPECT_EQ(Resolve("backup.map"), state_ + "/backup.map");
  EXPECT_EQ(Resolve("sub/backup.map"), state_ + "/sub/backup.map");
  EXPECT_EQ(Resolve("./backup.map"), state_ + "/./backup.map");
  // An absolute path that lies in the state directory names the same file.
  EXPECT_EQ(Resolve(state_ + "/backup.map"), state_ + "/backup.map");
  rules_.state_dir = state_ + "/";
  EXPECT_EQ(Resolve("backup.map"), state_ + "/backup.map");
}

TEST_F(MapPath, ParentComponentsAreRefused) {
  EXPECT_EQ(Resolve("../escape.map"), "refused:path_parent");
  EXPECT_NE(last_message_.find("'..' is not allowed"), std::string::npos) << last_message_;
  EXPECT_NE(last_message_.find(state_), std::string::npos) << last_message_;
  EXPECT_EQ(Resolve("sub/../../escape.map"), "refused:path_parent");
  EXPECT_EQ(Resolve(state_ + "/../elsewhere/x.map"), "refused:path_parent");
  EXPECT_EQ(Resolve("sub/.."), "refused:path_parent");
}

TEST_F(MapPath, AbsolutePathsElsewhereAreRefusedByDefault) {
  EXPECT_EQ(Resolve("/etc/viwid-test.map"), "refused:path_outside");
  EXPECT_NE(last_message_.find("persistence.map_dirs lists no other directory"), std::string::npos)
      << last_message_;
  EXPECT_EQ(Resolve(root_ + "/maps/a.map"), "refused:path_outside");
  // A directory whose name only starts like the state directory's.
  fs::create_directories(state_ + "-other");
  EXPECT_EQ(Resolve(state_ + "-other/a.map"), "refused:path_outside");
}

TEST_F(MapPath, ListedDirectoriesAllowAbsolutePaths) {
  rules_.map_dirs = {root_ + "/maps/"};
  EXPECT_EQ(Resolve(root_ + "/maps/a.map"), root_ + "/maps/a.map");
  EXPECT_EQ(Resolve(root_ + "/elsewhere/a.map"), "refused:path_outside");
  EXPECT_NE(last_message_.find(root_ + "/maps"), std::string::npos) << last_message_;
  // A name is still a name in the state directory, not in a listed one.
  EXPECT_EQ(Resolve("a.map"), state_ + "/a.map");
}

TEST_F(MapPath, SymlinksLeavingTheDirectoryAreRefused) {
  fs::create_directory_symlink(root_ + "/elsewhere", state_ + "/out");
  fs::create_symlink(root_ + "/elsewhere/secret.map", state_ + "/evil.map");
  fs::create_symlink(root_ + "/elsewhere/nothing.map", state_ + "/dangling.map");
  fs::create_symlink(state_ + "/sub", state_ + "/in");
  std::ofstream(state_ + "/sub/real.map") << "x";
  fs::create_symlink(state_ + "/sub/real.map", state_ + "/alias.map");
  EXPECT_EQ(Resolve("out/x.map"), "refused:path_symlink");
  EXPECT_NE(last_message_.find("through a symlink"), std::string::npos) << last_message_;
  EXPECT_EQ(Resolve(state_ + "/out/x.map"), "refused:path_symlink");
  EXPECT_EQ(Resolve("evil.map"), "refused:path_symlink");
  EXPECT_EQ(Resolve("dangling.map"), "refused:path_symlink");
  // Symlinks that stay inside are fine.
  EXPECT_EQ(Resolve("in/x.map"), state_ + "/in/x.map");
  EXPECT_EQ(Resolve("alias.map"), state_ + "/alias.map");
  // A listed directory is judged by where it really is, too.
  rules_.map_dirs = {root_ + "/maps"};
  fs::create_directory_symlink(root_ + "/elsewhere", root_ + "/maps/out");
  EXPECT_EQ(Resolve(root_ + "/maps/out/x.map"), "refused:path_symlink");
}

TEST_F(MapPath, AStateDirectoryBehindASymlinkIsJudgedByItsTarget) {
  // systemd's DynamicUser=: /var/lib/viwid -> /var/lib/private/viwid.
  fs::create_directory_symlink(state_, root_ + "/state-link");
  rules_.state_dir = root_ + "/state-link";
  EXPECT_EQ(Resolve("backup.map"), root_ + "/state-link/backup.map");
  EXPECT_EQ(Resolve(root_ + "/state-link/backup.map"), root_ + "/state-link/backup.map");
  EXPECT_EQ(Resolve(state_ + "/backup.map"), "refused:path_outside");
}

TEST_F(MapPath, MalformedNamesAreRefused) {
  EXPECT_EQ(Resolve("sub/"), "refused:path_invalid");
  EXPECT_EQ(Resolve("."), "refused:path_invalid");
  EXPECT_EQ(Resolve("/"), "refused:path_invalid");
  EXPECT_EQ(Resolve("nodir/x.map"), "refused:path_invalid");
  EXPECT_NE(last_message_.find("cannot be resolved"), std::string::npos) << last_message_;
  EXPECT_EQ(Resolve(std::string(5000, 'a')), "refused:path_invalid");
  std::string path;
  MapPathRefusal refusal;
  EXPECT_FALSE(ResolveMapPath(std::string("a\0b", 3), rules_, &path, &refusal));
  EXPECT_EQ(refusal.reason, "path_invalid");
}

}  // namespace
}  // namespace viwid::daemon
