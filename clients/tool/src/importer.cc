#include "viwid/tool/importer.h"

#include <algorithm>

#include "viwid/io/recording.h"
#include "viwid/io/version.h"
#include "viwid/tool/bearings_csv.h"
#include "viwid/tool/convert.h"
#include "viwid/tool/errors.h"
#include "viwid/tool/tum.h"

namespace viwid::tool {
namespace {

int KindRank(const v1::Envelope& e) {
  switch (e.payload_case()) {
    case v1::Envelope::kOdometry:
      return 0;
    case v1::Envelope::kBearing:
      return 1;
    case v1::Envelope::kCsi:
      return 2;
    default:
      return 3;
  }
}

std::string Seconds(int64_t ns) { return FormatNsAsSeconds(ns); }

}  // namespace

std::vector<v1::Envelope> MergeByTime(std::vector<v1::Envelope> envelopes) {
  std::stable_sort(envelopes.begin(), envelopes.end(),
                   [](const v1::Envelope& a, const v1::Envelope& b) {
                     const int64_t ta = EnvelopeTime(a), tb = EnvelopeTime(b);
                     if (ta != tb) return ta < tb;
                     return KindRank(a) < KindRank(b);
                   });
  return envelopes;
}

ImportReport Import(const ImportOptions& o) {
  if (o.odometry_tum.empty()) throw InputError("import needs --odometry FILE.tum");
  if (o.output.empty()) throw InputError("import needs --output FILE");
  ImportReport rep;
  std::vector<v1::Envelope> all;

  TumReadReport tum;
  const Trajectory odom = ReadTum(o.odometry_tum, &tum);
  if (odom.empty()) throw InputError(o.odometry_tum + ": no poses");
  if (tum.out_of_order) {
    rep.warnings.push_back(o.odometry_tum + ": " + std::to_string(tum.out_of_order) +
                           " line(s) out of time order (first at line " +
                           std::to_string(tum.first_out_of_order_line) + "); sorted");
  }
  if (tum.duplicate_times) {
    rep.warnings.push_back(o.odometry_tum + ": " + std::to_string(tum.duplicate_times) +
                           " line(s) repeat a timestamp; the first of each kept");
  }
  for (const StampedPose& p : odom) all.push_back(OdometryEnvelope(p, o.odometry_source));
  rep.odometry = odom.size();
  const int64_t t0 = odom.front().t_ns, t1 = odom.back().t_ns;

  auto check_span = [&](const std::string& file, int64_t a, int64_t b) {
    // A clock or unit mismatch (ms vs s, another epoch) shows as no overlap.
    if (b < t0 || a > t1) {
      rep.warnings.push_back(file + ": times " + Seconds(a) + ".." + Seconds(b) +
                             " s do not overlap the odometry's " + Seconds(t0) + ".." +
                             Seconds(t1) + " s — same clock?");
    }
  };

  auto add_csi = [&](std::vector<v1::CsiPacket> packets) {
    rep.csi += packets.size();
    for (v1::CsiPacket& p : packets) {
      v1::Envelope e;
      *e.mutable_csi() = std::move(p);
      all.push_back(std::move(e));
    }
  };

  if (!o.bearings_csv.empty()) {
    BearingsReadReport br;
    std::vector<CsvBearing> bearings = ReadBearingsCsv(o.bearings_csv, &br);
    if (br.out_of_order) {
      rep.warnings.push_back(o.bearings_csv + ": " + std::to_string(br.out_of_order) +
                             " row(s) out of time order (first at line " +
                             std::to_string(br.first_out_of_order_line) + "); sorted");
    }
    for (CsvBearing& b : bearings) {
      if (o.bearings_front_back_ambiguous) b.front_back_ambiguous = true;
      if (b.front_back_ambiguous) ++rep.ambiguous_bearings;
      all.push_back(BearingEnvelope(b));
    }
    rep.bearings = bearings.size();
    if (!bearings.empty()) check_span(o.bearings_csv, bearings.front().t_ns, bearings.back().t_ns);
  }

  for (const std::string& f : o.csi_npz) {
    NpzCsiReport cr;
    std::vector<v1::CsiPacket> packets = ReadNpzCsi(f, o.csi, &cr);
    if (cr.out_of_order) {
      rep.warnings.push_back(f + ": " + std::to_string(cr.out_of_order) +
                             " packet(s) out of time order (first: packet " +
                             std::to_string(cr.first_out_of_order_packet) + "); sorted");
    }
    if (cr.rejected) {
      rep.warnings.push_back(
          f + ": " + std::to_string(cr.rejected) +
          " packet(s) refused by the input checks and skipped (first: " + cr.first_rejected + ")");
    }
    if (!packets.empty())
      check_span(f, packets.front().timestamp_ns(), packets.back().timestamp_ns());
    add_csi(std::move(packets));
  }

  for (const std::string& f : o.nexmon_pcap) {
    NexmonPcapReport nr;
    std::vector<v1::CsiPacket> packets = ReadNexmonPcap(f, o.nexmon, &nr);
    if (nr.out_of_order) {
      rep.warnings.push_back(f + ": " + std::to_string(nr.out_of_order) +
                             " packet(s) out of time order; sorted");
    }
    const std::string problems = nr.Problems();
    if (!problems.empty()) rep.warnings.push_back(f + ": " + problems);
    if (packets.empty()) {
      rep.warnings.push_back(f + ": no CSI packet (" + nr.counts.Summary() + ", " +
                             std::to_string(nr.other_traffic) + " record(s) of other traffic)");
    } else {
      check_span(f, packets.front().timestamp_ns(), packets.back().timestamp_ns());
    }
    add_csi(std::move(packets));
  }

  all = MergeByTime(std::move(all));
  v1::RecordingHeader header;
  header.set_producer(std::string("viwid import ") + io::Version());
  header.set_start_time_ns(EnvelopeTime(all.front()));
  const std::string source = o.rosbag.empty() ? o.odometry_tum : o.rosbag;
  header.set_description(o.description.empty() ? "imported from " + source : o.description);
  auto& md = *header.mutable_metadata();
  if (o.rosbag.empty()) {
    md["odometry"] = o.odometry_tum;
  } else {
    md["rosbag"] = o.rosbag;
  }
  if (!o.bearings_csv.empty()) md["bearings"] = o.bearings_csv;
  for (size_t i = o.rosbag.empty() ? 0 : o.rosbag_csi_files; i < o.csi_npz.size(); ++i) {
    md["csi_" + std::to_string(i)] = o.csi_npz[i];
  }
  for (size_t i = 0; i < o.nexmon_pcap.size(); ++i) {
    (*header.mutable_metadata())["nexmon_pcap_" + std::to_string(i)] = o.nexmon_pcap[i];
  }
  io::RecordingWriter w;
  std::string error;
  if (!w.Open(o.output, header, &error)) throw InputError(error);
  for (const v1::Envelope& e : all) {
    if (!w.Append(e, &error)) throw InputError(error);
  }
  if (!w.Close(&error)) throw InputError(error);
  rep.records = all.size();
  return rep;
}

}  // namespace viwid::tool
