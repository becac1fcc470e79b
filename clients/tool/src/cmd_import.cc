// viwid import --odometry O.tum [--bearings B.csv] [--csi F.npz ...] [--nexmon-pcap F.pcap ...]
//              --output R
// viwid import --rosbag B.bag [--csi-topic T ...] [--odometry-topic T] --output R
#include <iostream>
#include <optional>

#include "viwid/io/temp_dir.h"
#include "viwid/tool/args.h"
#include "viwid/tool/commands.h"
#include "viwid/tool/convert.h"
#include "viwid/tool/errors.h"
#include "viwid/tool/importer.h"
#include "viwid/tool/nexmon_flags.h"
#include "viwid/tool/rosbag_import.h"

namespace viwid::tool {
namespace {

// The importer's warnings name the reader's temporary files; the user knows
// the bag.
std::string NameTheBag(std::string text, const std::string& dir, const std::string& bag) {
  for (size_t at = text.find(dir); at != std::string::npos; at = text.find(dir, at)) {
    text.replace(at, dir.size(), bag + ":");
    at += bag.size() + 1;
  }
  return text;
}

}  // namespace

int CmdImport(int argc, char** argv) {
  ArgParser p("import",
              "--odometry O.tum [--bearings B.csv] [--csi F.npz ...] [--nexmon-pcap F.pcap ...] "
              "--output R\n"
              "       viwid import --rosbag B.bag [--csi-topic T ...] [--odometry-topic T] "
              "--output R\n"
              "       viwid import --rosbag B.bag --list-topics",
              "Turns plain files from a robot into a viwid recording:\n"
              "  odometry  TUM lines 't x y z qx qy qz qw' (t in seconds, odom <- body)\n"
              "  bearings  CSV whose header names the columns t,ap_id,bearing_rad,rssi_dbm\n"
              "            (any order; azimuth of the AP in the array frame, counter-clockwise\n"
              "            from the array's +x) and optionally front_back_ambiguous (0/1)\n"
              "  csi       WiROS-style .npz with H [packets, subcarriers, rx, tx], rssi, t\n"
              "  nexmon    tcpdump captures of nexmon_csi's UDP frames (port 5500): one CSI\n"
              "            packet per WiFi frame, its cores and streams assembled (the masks\n"
              "            given to makecsiparams -C / -N), the AP named by its MAC\n"
              "  rosbag    a ROS 1 bag: rf_msgs/Wifi CSI and nav_msgs/Odometry or\n"
              "            geometry_msgs/PoseStamped odometry (header stamps); needs\n"
              "            Debian's python3-rosbag\n"
              "All inputs must share one clock. Unsorted inputs are sorted (and reported);\n"
              "a malformed line stops the import with FILE:LINE and the reason.");
  p.AddOption("odometry", "O.tum", "odometry in TUM format (required without --rosbag)");
  p.AddOption("rosbag", "B.bag", "a ROS 1 bag with the odometry and (optionally) CSI");
  p.AddMultiOption("csi-topic", "T",
                   "--rosbag: an rf_msgs/Wifi topic (default: every one in the bag)");
  p.AddOption("odometry-topic", "T",
              "--rosbag: the nav_msgs/Odometry or geometry_msgs/PoseStamped topic "
              "(default: the bag's only one)");
  p.AddFlag("list-topics", "--rosbag: list the bag's topics, types and counts, and stop");
  p.AddOption("bearings", "B.csv", "bearings CSV");
  p.AddFlag("front-back-ambiguous",
            "every bearing of B.csv is front/back ambiguous (a linear array: the true "
            "direction may be pi - azimuth), whatever its front_back_ambiguous column says");
  p.AddMultiOption("csi", "F.npz", "raw CSI archive(s)");
  p.AddMultiOption("nexmon-pcap", "F.pcap", "nexmon_csi capture(s) (pcap or pcapng)");
  AddNexmonOptions(p, "nexmon-");
  p.AddOption("nexmon-port", "PORT", "UDP port of the frames", "5500");
  p.AddOption("output", "R", "the recording to write (required)");
  p.AddOption("odometry-source", "KIND", "vio, lio, wheel or other", "other");
  p.AddOption("csi-ap", "ID", "AP identity for the CSI (default: the file's 'mac', else its name)");
  p.AddOption("csi-channel", "N", "802.11 channel of the CSI (default: the file's 'chan')");
  p.AddOption("csi-bandwidth", "MHZ", "20, 40 or 80 (default: the file's 'bw', else from H)");
  p.AddOption("description", "TEXT", "free text stored in the recording header");
  if (!p.Parse(argc, argv)) {
    std::cout << p.Help();
    return 0;
  }
  const bool rosbag = p.Has("rosbag");
  if (!rosbag && (p.Has("csi-topic") || p.Has("odometry-topic") || p.GetFlag("list-topics"))) {
    throw UsageError("--csi-topic, --odometry-topic and --list-topics need --rosbag");
  }
  if (rosbag && p.GetFlag("list-topics")) {
    ListRosbagTopics(p.Get("rosbag"));
    return 0;
  }
  if (rosbag && p.Has("odometry")) {
    throw UsageError("--odometry and --rosbag both give the odometry; use one");
  }
  if (!rosbag && !p.Has("odometry")) throw UsageError("--odometry (or --rosbag) is required");
  if (!p.Has("output")) throw UsageError("--output is required");
  ImportOptions o;
  o.odometry_tum = p.Get("odometry");
  o.bearings_csv = p.Get("bearings");
  o.bearings_front_back_ambiguous = p.Has("front-back-ambiguous");
  if (o.bearings_front_back_ambiguous && o.bearings_csv.empty()) {
    throw UsageError("--front-back-ambiguous needs --bearings");
  }
  o.csi_npz = p.GetAll("csi");
  std::optional<io::TempDir> bag_dir;
  if (rosbag) {
    bag_dir.emplace("viwid-rosbag-");
    RosbagOptions ro;
    ro.bag = p.Get("rosbag");
    ro.csi_topics = p.GetAll("csi-topic");
    ro.odometry_topic = p.Get("odometry-topic");
    RosbagFiles files = ConvertRosbag(ro, bag_dir->path());
    o.rosbag = ro.bag;
    o.odometry_tum = files.odometry_tum;
    o.rosbag_csi_files = files.csi_npz.size();
    o.csi_npz.insert(o.csi_npz.begin(), files.csi_npz.begin(), files.csi_npz.end());
  }
  o.output = p.Get("output");
  o.description = p.Get("description");
  if (!ParseOdometrySource(p.Get("odometry-source"), &o.odometry_source)) {
    throw UsageError("--odometry-source must be vio, lio, wheel or other");
  }
  o.csi.ap_id = p.Get("csi-ap");
  if (p.Has("csi-channel")) o.csi.channel = p.GetInt("csi-channel", 1, 255);
  if (p.Has("csi-bandwidth")) {
    o.csi.bandwidth_mhz = p.GetInt("csi-bandwidth", 20, 80);
    if (o.csi.bandwidth_mhz != 20 && o.csi.bandwidth_mhz != 40 && o.csi.bandwidth_mhz != 80) {
      throw UsageError("--csi-bandwidth must be 20, 40 or 80");
    }
  }
  o.nexmon_pcap = p.GetAll("nexmon-pcap");
  o.nexmon.chip = NexmonOptionsFrom(p, "nexmon-", &o.nexmon.assembly);
  o.nexmon.udp_port = static_cast<uint16_t>(p.GetInt("nexmon-port", 1, 65535));
  ImportReport r;
  try {
    r = Import(o);
  } catch (const InputError& e) {
    if (!bag_dir) throw;
    throw InputError(NameTheBag(e.what(), bag_dir->path() + "/", o.rosbag));
  }
  for (const std::string& w : r.warnings) {
    std::cerr << "viwid import: warning: "
              << (bag_dir ? NameTheBag(w, bag_dir->path() + "/", o.rosbag) : w) << "\n";
  }
  std::cout << "wrote " << o.output << ": " << r.records << " records (" << r.odometry
            << " odometry, " << r.bearings << " bearings";
  if (r.ambiguous_bearings) {
    std::cout << " of which " << r.ambiguous_bearings << " front/back ambiguous";
  }
  std::cout << ", " << r.csi << " CSI packets)\n";
  return 0;
}

}  // namespace viwid::tool
