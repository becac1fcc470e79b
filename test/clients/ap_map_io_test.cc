// AP map files: CSV round trip, malformed lines, JSON export.
#include "viwid/tool/ap_map_io.h"

#include <gtest/gtest.h>

#include "viwid/tool/errors.h"

namespace viwid::tool {
namespace {

TEST(ApMapIo, CsvRoundTrip) {
  const std::vector<ApPosition> aps = {{"02:00:00:00:00:01", {1.5, 2.25, 2.75}},
                                       {"lab-ap", {-3, 0, 2.5}}};
  const auto back = ParseApCsv(FormatApCsv(aps), "x");
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(back[1].id, "lab-ap");
  EXPECT_DOUBLE_EQ(back[0].position.y(), 2.25);
}

TEST(ApMapIo, MalformedLinesAreNamed) {
  try {
    ParseApCsv("ap_id,x,y,z\na,1,2,3\nb,1,two,3\n", "aps.csv");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("aps.csv:3: coordinate 'two'", 0), 0u) << e.what();
  }
  EXPECT_THROW(ParseApCsv("ap_id,x,y,z\na,1,2,3\na,1,2,3\n", "x"), InputError);  // repeated
  EXPECT_THROW(ParseApCsv("id,x,y,z\n", "x"), InputError);
}

TEST(ApMapIo, JsonCarriesIdsPositionsAndState) {
  v1::ApMap map;
  v1::ApEstimate* e = map.add_aps();
  e->set_ap_mac("aa:bb");
  e->mutable_position()->set_x(1.25);
  e->set_state(v1::AP_STATE_ACTIVE);
  e->set_observation_count(7);
  const std::string j = FormatApMapJson(map);
  EXPECT_NE(j.find("\"ap_id\":\"aa:bb\""), std::string::npos);
  EXPECT_NE(j.find("\"position\":[1.25,0,0]"), std::string::npos);
  EXPECT_NE(j.find("\"state\":\"AP_STATE_ACTIVE\""), std::string::npos);
  EXPECT_NE(j.find("\"observations\":7"), std::string::npos);
}

TEST(ApMapIo, CsvLeavesOutApsWithoutAPosition) {
  v1::ApMap map;
  map.add_aps()->set_ap_mac("placed");
  map.mutable_aps(0)->set_state(v1::AP_STATE_ACTIVE);
  map.add_aps()->set_ap_mac("waiting");
  map.mutable_aps(1)->set_state(v1::AP_STATE_BUFFERING);
  const auto aps = ApPositions(map);
  ASSERT_EQ(aps.size(), 1u);
  EXPECT_EQ(aps[0].id, "placed");
  EXPECT_NE(FormatApMapJson(map).find("\"waiting\""), std::string::npos);
}

}  // namespace
}  // namespace viwid::tool
