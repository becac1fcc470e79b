#include "viwid/tool/eval_report.h"

#include <cmath>
#include <cstdio>
#include <functional>

#include "viwid/tool/json.h"

namespace viwid::tool {
namespace {

void StatsJson(JsonWriter& j, const std::string& key, const Stats& s) {
  j.Key(key).BeginObject();
  j.Key("n").Integer(static_cast<long long>(s.n));
  j.Key("mean").Number(s.mean);
  j.Key("rmse").Number(s.rmse);
  j.Key("median").Number(s.median);
  j.Key("p90").Number(s.p90);
  j.Key("p99").Number(s.p99);
  j.Key("max").Number(s.max);
  j.EndObject();
}

void AlignedJson(JsonWriter& j, const std::string& key, const AlignedResult& a) {
  j.Key(key).BeginObject();
  StatsJson(j, "trans_m", a.trans);
  StatsJson(j, "trans_xy_m", a.trans_xy);
  StatsJson(j, "rot_deg", a.rot_deg);
  const Eigen::Matrix4d m = a.alignment.matrix();
  std::vector<double> rows(16);
  // Eigen is column-major; JSON carries the 4x4 row-major.
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) rows[static_cast<size_t>(r * 4 + c)] = m(r, c);
  j.Key("alignment_row_major").NumberArray(rows);
  j.EndObject();
}

void TrajectoryJson(JsonWriter& j, const std::string& key, const TrajectoryResult& t) {
  j.Key(key).BeginObject();
  j.Key("estimate_poses").Integer(static_cast<long long>(t.estimate_poses));
  j.Key("matched").Integer(static_cast<long long>(t.matched));
  j.Key("duration_s").Number(t.duration_s);
  j.Key("gt_length_m").Number(t.gt_length_m);
  AlignedJson(j, "unaligned", t.unaligned);
  AlignedJson(j, "se3", t.se3);
  AlignedJson(j, "se2", t.se2);
  j.Key("rpe").BeginObject();
  j.Key("delta_s").Number(t.rpe_delta_s);
  StatsJson(j, "trans_m", t.rpe_trans_m);
  StatsJson(j, "rot_deg", t.rpe_rot_deg);
  j.EndObject();
  j.EndObject();
}

std::string Cell(double v, const char* fmt = "%.3f") {
  if (!std::isfinite(v)) return "-";
  char buf[32];
  std::snprintf(buf, sizeof(buf), fmt, v);
  return buf;
}

}  // namespace

std::string FormatEvalJson(const EvalReport& r) {
  JsonWriter j;
  j.BeginObject();
  TrajectoryJson(j, "estimate", r.estimate);
  if (r.odometry) TrajectoryJson(j, "odometry", *r.odometry);
  if (r.aps) {
    j.Key("aps").BeginObject();
    StatsJson(j, "error_m", r.aps->error_m);
    StatsJson(j, "error_xy_m", r.aps->error_xy_m);
    StatsJson(j, "error_se3_m", r.aps->error_se3_m);
    j.Key("extra_estimated").Integer(static_cast<long long>(r.aps->extra_estimated));
    j.Key("per_ap").BeginArray();
    for (const ApError& a : r.aps->aps) {
      j.BeginObject();
      j.Key("ap_id").String(a.id);
      j.Key("estimated").Bool(a.estimated);
      j.Key("truth").NumberArray({a.truth.x(), a.truth.y(), a.truth.z()});
      if (a.estimated) {
        j.Key("estimate").NumberArray({a.estimate.x(), a.estimate.y(), a.estimate.z()});
        j.Key("error_m").Number(a.error_m);
        j.Key("error_xy_m").Number(a.error_xy_m);
        j.Key("error_se3_m").Number(a.error_se3_m);
        j.Key("error_se3_xy_m").Number(a.error_se3_xy_m);
      }
      j.EndObject();
    }
    j.EndArray();
    j.EndObject();
  }
  j.EndObject();
  return j.str() + "\n";
}

std::string FormatEvalTable(const EvalReport& r) {
  using Getter = std::function<double(const TrajectoryResult&)>;
  struct Row {
    std::string label;
    Getter get;
  };
  auto stats_rows = [](const std::string& prefix, const std::string& unit,
                       std::function<const Stats&(const TrajectoryResult&)> s) {
    return std::vector<Row>{
        {prefix + " median " + unit, [s](const TrajectoryResult& t) { return s(t).median; }},
        {prefix + " p90 " + unit, [s](const TrajectoryResult& t) { return s(t).p90; }},
        {prefix + " p99 " + unit, [s](const TrajectoryResult& t) { return s(t).p99; }},
    };
  };
  std::vector<Row> rows;
  auto add = [&rows](std::vector<Row> more) { rows.insert(rows.end(), more.begin(), more.end()); };
  add(stats_rows("XY error, unaligned", "[m]",
                 [](const TrajectoryResult& t) -> const Stats& { return t.unaligned.trans_xy; }));
  add(stats_rows("3D error, unaligned", "[m]",
                 [](const TrajectoryResult& t) -> const Stats& { return t.unaligned.trans; }));
  add(stats_rows("yaw/rot error, unaligned", "[deg]",
                 [](const TrajectoryResult& t) -> const Stats& { return t.unaligned.rot_deg; }));
  add(stats_rows("3D error, SE(3)-aligned", "[m]",
                 [](const TrajectoryResult& t) -> const Stats& { return t.se3.trans; }));
  add(stats_rows("rot error, SE(3)-aligned", "[deg]",
                 [](const TrajectoryResult& t) -> const Stats& { return t.se3.rot_deg; }));
  add(stats_rows("XY error, SE(2)-aligned", "[m]",
                 [](const TrajectoryResult& t) -> const Stats& { return t.se2.trans_xy; }));
  rows.push_back(
      {"RPE trans median [m]", [](const TrajectoryResult& t) { return t.rpe_trans_m.median; }});
  rows.push_back(
      {"RPE rot median [deg]", [](const TrajectoryResult& t) { return t.rpe_rot_deg.median; }});

  std::string out;
  char buf[256];
  std::snprintf(buf, sizeof(buf), "%-36s %12s%s\n", "metric", "viwid",
                r.odometry ? "     odometry" : "");
  out += buf;
  for (const Row& row : rows) {
    std::snprintf(buf, sizeof(buf), "%-36s %12s", row.label.c_str(),
                  Cell(row.get(r.estimate)).c_str());
    out += buf;
    if (r.odometry) {
      std::snprintf(buf, sizeof(buf), " %12s", Cell(row.get(*r.odometry)).c_str());
      out += buf;
    }
    out += "\n";
  }
  std::snprintf(buf, sizeof(buf),
                "(%zu poses matched over %.1f s, %.1f m of ground truth;"
                " RPE over %.2f s)\n",
                r.estimate.matched, r.estimate.duration_s, r.estimate.gt_length_m,
                r.estimate.rpe_delta_s);
  out += buf;
  if (r.aps) {
    out += "\nAP position errors [m]:\n";
    std::snprintf(buf, sizeof(buf), "  %-20s %9s %9s %12s\n", "ap_id", "3D", "XY", "3D SE(3)");
    out += buf;
    for (const ApError& a : r.aps->aps) {
      std::snprintf(buf, sizeof(buf), "  %-20s %9s %9s %12s\n", a.id.c_str(),
                    a.estimated ? Cell(a.error_m).c_str() : "missing",
                    a.estimated ? Cell(a.error_xy_m).c_str() : "-",
                    a.estimated ? Cell(a.error_se3_m).c_str() : "-");
      out += buf;
    }
    std::snprintf(buf, sizeof(buf), "  %-20s %9s %9s %12s\n", "median",
                  Cell(r.aps->error_m.median).c_str(), Cell(r.aps->error_xy_m.median).c_str(),
                  Cell(r.aps->error_se3_m.median).c_str());
    out += buf;
  }
  return out;
}

}  // namespace viwid::tool
