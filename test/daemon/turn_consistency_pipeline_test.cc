// The array self-check inside the daemon's Pipeline, on simulated raw CSI of
// the 19 mm square (rows in SQUARE_19MM order) through the real frontend:
// the right layout is consistent; the same CSI read with WiROS's order
// (a permutation) or with the square listed clockwise (a mirror) is caught,
// per AP and overall, with the likely cause.
#include <gtest/gtest.h>

#include <iostream>

#include "sim_feed.h"
#include "viwid/daemon/pipeline.h"
#include "viwid/io/config.h"

namespace viwid::daemon::testing {
namespace {

// The feed's matching configuration with another array block.
std::string WithLayout(const std::string& config_text, const std::string& layout) {
  std::string text = config_text;
  const std::string from = "layout: SQUARE_19MM";
  text.replace(text.find(from), from.size(), layout);
  return text;
}

est::TurnConsistencyReport RunPipeline(const Feed& feed, const std::string& config_text) {
  v1::DaemonConfig config;
  std::string error;
  EXPECT_TRUE(io::ParseDaemonConfig(config_text, "test", &config, &error)) << error;
  PipelineOptions options;
  EXPECT_TRUE(MakePipelineOptions(config, &options, &error)) << error;
  DaemonCounters counters;
  auto pipeline = Pipeline::Create(options, &counters, &error);
  EXPECT_NE(pipeline, nullptr) << error;
  if (!pipeline) return {};
  PipelineOutput out;
  for (const auto& e : feed.envelopes) {
    out.Clear();
    pipeline->Process(e, &out);
  }
  out.Clear();
  pipeline->Flush(&out);
  const est::TurnConsistencyReport r = pipeline->TurnCheck();
  std::cout << "overall " << est::ToString(r.overall.verdict) << " over " << r.overall.turns
            << " turns, ratio " << r.overall.median_ratio << ", agreeing " << r.overall.agreeing
            << "; per AP:";
  for (const auto& ap : r.aps) {
    std::cout << " " << ap.ap_id << " " << est::ToString(ap.verdict) << " (" << ap.turns << ", "
              << ap.median_ratio << ")";
  }
  std::cout << std::endl;
  return r;
}

class TurnConsistencyPipeline : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    FeedOptions fo;
    fo.duration_s = 240;
    fo.csi = true;
    feed_ = new Feed(MakeFeed(fo));
  }
  static void TearDownTestSuite() {
    delete feed_;
    feed_ = nullptr;
  }
  static Feed* feed_;
};
Feed* TurnConsistencyPipeline::feed_ = nullptr;

TEST_F(TurnConsistencyPipeline, TheRightLayoutIsConsistent) {
  const est::TurnConsistencyReport r = RunPipeline(*feed_, MatchingConfigText(feed_->run));
  EXPECT_EQ(r.overall.verdict, est::TurnVerdict::kConsistent);
  EXPECT_NEAR(r.overall.median_ratio, 1.0, 0.15);
  EXPECT_GE(r.aps.size(), 2u);
}

TEST_F(TurnConsistencyPipeline, APermutedLayoutIsInconsistent) {
  const est::TurnConsistencyReport r =
      RunPipeline(*feed_, WithLayout(MatchingConfigText(feed_->run), "layout: WIROS_SQUARE"));
  EXPECT_EQ(r.overall.verdict, est::TurnVerdict::kInconsistent);
  EXPECT_NE(std::string(est::LikelyCause(r.overall.verdict)).find("antenna order"),
            std::string::npos);
}

TEST_F(TurnConsistencyPipeline, AMirroredLayoutMovesWithTheYaw) {
  // The square listed clockwise: (+h,+h), (+h,-h), (-h,-h), (-h,+h).
  const std::string clockwise =
      "layout: CUSTOM\n  antenna_xy: [0.0095, 0.0095, 0.0095, -0.0095, -0.0095, -0.0095, "
      "-0.0095, 0.0095]";
  const est::TurnConsistencyReport r =
      RunPipeline(*feed_, WithLayout(MatchingConfigText(feed_->run), clockwise));
  EXPECT_EQ(r.overall.verdict, est::TurnVerdict::kMovesWithYaw);
  EXPECT_NEAR(r.overall.median_ratio, -1.0, 0.15);
}

}  // namespace
}  // namespace viwid::daemon::testing
