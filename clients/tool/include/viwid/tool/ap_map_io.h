// AP maps as files: CSV `ap_id,x,y,z` (metres, map frame; ap_id as given in
// the input) and JSON (positions plus what the estimator knows: covariance,
// observation count, state). The truth files `viwid simulate` writes use the
// same CSV.
#pragma once

#include <string>
#include <vector>

#include "viwid/tool/eval.h"
#include "viwid/v1/estimates.pb.h"

namespace viwid::tool {

// Reads a CSV with the header `ap_id,x,y,z` (further columns ignored, '#'
// comments). Throws InputError ("FILE:LINE: reason") on a malformed line or a
// repeated ap_id.
std::vector<ApPosition> ReadApCsv(const std::string& path);
std::vector<ApPosition> ParseApCsv(const std::string& text, const std::string& name);
std::string FormatApCsv(const std::vector<ApPosition>& aps);

// The positioned APs of a map: those still buffering (no position yet) are
// left out of the CSV; the JSON lists every AP with its state.
std::vector<ApPosition> ApPositions(const v1::ApMap& map);
std::string FormatApMapJson(const v1::ApMap& map);
// Writes `map` as JSON when path ends in ".json", else as CSV.
void WriteApMap(const std::string& path, const v1::ApMap& map);

}  // namespace viwid::tool
