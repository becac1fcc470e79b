// The tools' glog set-up: library messages (warnings and errors) are counted
// by where they were logged and kept off stderr.
#include "viwid/tool/logging.h"

#include <glog/logging.h>
#include <gtest/gtest.h>

#include <string>

namespace viwid::tool {
namespace {

void WarnFromOneLine(int i) { LOG(WARNING) << "rank deficient " << i; }

TEST(ToolLogging, WarningsAreCountedBySiteAndNotPrinted) {
  InitToolLogging("viwid_clients_test");
  const LibraryLogCounts before = LibraryLogs();
  ::testing::internal::CaptureStderr();
  for (int i = 0; i < 3; ++i) WarnFromOneLine(i);
  LOG(INFO) << "chatter";
  LOG(ERROR) << "covariance failed";
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(err.find("rank deficient"), std::string::npos) << err;
  EXPECT_EQ(err.find("chatter"), std::string::npos) << err;
  EXPECT_EQ(err.find("Logging before InitGoogleLogging"), std::string::npos) << err;
  EXPECT_EQ(err.find("covariance failed"), std::string::npos) << err;

  const LibraryLogCounts after = LibraryLogs();
  EXPECT_EQ(after.warnings - before.warnings, 3u);
  EXPECT_EQ(after.errors - before.errors, 1u);
  EXPECT_EQ(after.info - before.info, 1u);
  EXPECT_FALSE(after.shown);
  // One site for the three warnings, with the first message.
  size_t sites_with_three = 0;
  for (const auto& [where, site] : after.warning_sites) {
    if (where.rfind("logging_test.cc:", 0) == 0 && site.count == 3) {
      ++sites_with_three;
      EXPECT_EQ(site.first_message, "rank deficient 0");
    }
  }
  EXPECT_EQ(sites_with_three, 1u);
  const std::string report = ReportLibraryLogs();
  EXPECT_NE(report.find("library log: "), std::string::npos) << report;
  EXPECT_NE(report.find("3 x logging_test.cc:"), std::string::npos) << report;
  EXPECT_NE(report.find("(not shown; viwid -v shows them)"), std::string::npos) << report;
  EXPECT_NE(report.find(" covariance failed\n"), std::string::npos) << report;
}

}  // namespace
}  // namespace viwid::tool
