#include "viwid/tool/ap_map_io.h"

#include <cstdio>
#include <set>
#include <sstream>

#include "viwid/tool/errors.h"
#include "viwid/tool/json.h"
#include "viwid/tool/text.h"

namespace viwid::tool {

std::vector<ApPosition> ParseApCsv(const std::string& text, const std::string& name) {
  std::vector<ApPosition> out;
  std::set<std::string> ids;
  std::istringstream in(text);
  std::string line;
  int lineno = 0;
  bool header = false;
  while (std::getline(in, line)) {
    ++lineno;
    const std::string body = Trim(StripComment(line, '#'));
    if (body.empty()) continue;
    const std::vector<std::string> f = SplitFields(body, ',');
    if (!header) {
      if (f.size() < 4 || f[0] != "ap_id" || f[1] != "x" || f[2] != "y" || f[3] != "z") {
        throw InputError(name, lineno, "expected the header 'ap_id,x,y,z'");
      }
      header = true;
      continue;
    }
    if (f.size() < 4) {
      throw InputError(name, lineno,
                       "expected 4 fields 'ap_id,x,y,z', got " + std::to_string(f.size()));
    }
    ApPosition a;
    a.id = f[0];
    if (a.id.empty()) throw InputError(name, lineno, "empty ap_id");
    for (int k = 0; k < 3; ++k) {
      if (!ParseFiniteDouble(f[static_cast<size_t>(k) + 1], &a.position[k])) {
        throw InputError(
            name, lineno,
            "coordinate '" + f[static_cast<size_t>(k) + 1] + "' is not a finite number");
      }
    }
    if (!ids.insert(a.id).second) throw InputError(name, lineno, "ap_id '" + a.id + "' repeated");
    out.push_back(a);
  }
  if (!header) throw InputError(name, 1, "empty file: no header 'ap_id,x,y,z'");
  return out;
}

std::vector<ApPosition> ReadApCsv(const std::string& path) {
  return ParseApCsv(ReadFileText(path), path);
}

std::string FormatApCsv(const std::vector<ApPosition>& aps) {
  std::string out = "ap_id,x,y,z\n";
  char buf[128];
  for (const ApPosition& a : aps) {
    std::snprintf(buf, sizeof(buf), ",%.6f,%.6f,%.6f\n", a.position.x(), a.position.y(),
                  a.position.z());
    out += a.id;
    out += buf;
  }
  return out;
}

std::vector<ApPosition> ApPositions(const v1::ApMap& map) {
  std::vector<ApPosition> out;
  for (const v1::ApEstimate& e : map.aps()) {
    if (e.state() == v1::AP_STATE_BUFFERING) continue;  // no position yet
    ApPosition a;
    a.id = e.ap_mac();
    a.position = Eigen::Vector3d(e.position().x(), e.position().y(), e.position().z());
    out.push_back(a);
  }
  return out;
}

std::string FormatApMapJson(const v1::ApMap& map) {
  JsonWriter j;
  j.BeginObject();
  j.Key("frame_id").String(map.frame_id().empty() ? "map" : map.frame_id());
  j.Key("timestamp_ns").Integer(map.timestamp_ns());
  j.Key("aps").BeginArray();
  for (const v1::ApEstimate& e : map.aps()) {
    j.BeginObject();
    j.Key("ap_id").String(e.ap_mac());
    j.Key("position").NumberArray({e.position().x(), e.position().y(), e.position().z()});
    j.Key("covariance").NumberArray({e.covariance().begin(), e.covariance().end()});
    j.Key("observations").Integer(static_cast<long long>(e.observation_count()));
    j.Key("first_seen_ns").Integer(e.first_seen_ns());
    j.Key("last_seen_ns").Integer(e.last_seen_ns());
    j.Key("state").String(v1::ApState_Name(e.state()));
    j.EndObject();
  }
  j.EndArray();
  j.EndObject();
  return j.str() + "\n";
}

void WriteApMap(const std::string& path, const v1::ApMap& map) {
  const bool json = path.size() >= 5 && path.compare(path.size() - 5, 5, ".json") == 0;
  WriteFileText(path, json ? FormatApMapJson(map) : FormatApCsv(ApPositions(map)));
}

}  // namespace viwid::tool
