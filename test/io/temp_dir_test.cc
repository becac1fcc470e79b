// TempDir: a fresh directory below the base, gone with its contents after
// the object; a clear error when it cannot be made.
#include "viwid/io/temp_dir.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

namespace viwid::io {
namespace {

namespace fs = std::filesystem;

TEST(TempDir, IsFreshBelowTheBaseAndRemovedWithItsContents) {
  const TempDir base("viwid-temp-dir-test-");
  std::string path;
  {
    const TempDir a("scratch-", base.path());
    const TempDir b("scratch-", base.path());
    path = a.path();
    EXPECT_NE(a.path(), b.path());
    EXPECT_EQ(fs::path(a.path()).parent_path(), fs::path(base.path()));
    EXPECT_EQ(fs::path(a.path()).filename().string().rfind("scratch-", 0), 0u);
    ASSERT_TRUE(fs::is_directory(a.path()));
    fs::create_directory(a.path() + "/sub");
    std::ofstream(a.path() + "/sub/file") << "x";
  }
  EXPECT_FALSE(fs::exists(path));
  EXPECT_TRUE(fs::is_directory(base.path()));
}

TEST(TempDir, AMissingBaseIsAnErrorThatNamesIt) {
  const TempDir base("viwid-temp-dir-test-");
  const std::string missing = base.path() + "/no/such/dir";
  try {
    const TempDir t("scratch-", missing);
    FAIL() << "made " << t.path();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(missing), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("No such file"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace viwid::io
