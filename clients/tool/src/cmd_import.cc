// viwid import --odometry O.tum [--bearings B.csv] [--csi F.npz ...] [--nexmon-pcap F.pcap ...]
//              --output R
#include <iostream>

#include "viwid/tool/args.h"
#include "viwid/tool/commands.h"
#include "viwid/tool/convert.h"
#include "viwid/tool/importer.h"
#include "viwid/tool/nexmon_flags.h"

namespace viwid::tool {

int CmdImport(int argc, char** argv) {
  ArgParser p("import",
              "--odometry O.tum [--bearings B.csv] [--csi F.npz ...] [--nexmon-pcap F.pcap ...] "
              "--output R",
              "Turns plain files from a robot into a viwid recording:\n"
              "  odometry  TUM lines 't x y z qx qy qz qw' (t in seconds, odom <- body)\n"
              "  bearings  CSV whose header names the columns t,ap_id,bearing_rad,rssi_dbm\n"
              "            (any order; azimuth of the AP in the array frame, counter-clockwise\n"
              "            from the array's +x) and optionally front_back_ambiguous (0/1)\n"
              "  csi       WiROS-style .npz with H [packets, subcarriers, rx, tx], rssi, t\n"
              "  nexmon    tcpdump captures of nexmon_csi's UDP frames (port 5500): one CSI\n"
              "            packet per WiFi frame, its cores and streams assembled (the masks\n"
              "            given to makecsiparams -C / -N), the AP named by its MAC\n"
              "All inputs must share one clock. Unsorted inputs are sorted (and reported);\n"
              "a malformed line stops the import with FILE:LINE and the reason.");
  p.AddOption("odometry", "O.tum", "odometry in TUM format (required)");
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
  if (!p.Has("odometry")) throw UsageError("--odometry is required");
  if (!p.Has("output")) throw UsageError("--output is required");
  ImportOptions o;
  o.odometry_tum = p.Get("odometry");
  o.bearings_csv = p.Get("bearings");
  o.bearings_front_back_ambiguous = p.Has("front-back-ambiguous");
  if (o.bearings_front_back_ambiguous && o.bearings_csv.empty()) {
    throw UsageError("--front-back-ambiguous needs --bearings");
  }
  o.csi_npz = p.GetAll("csi");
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
  const ImportReport r = Import(o);
  for (const std::string& w : r.warnings) std::cerr << "viwid import: warning: " << w << "\n";
  std::cout << "wrote " << o.output << ": " << r.records << " records (" << r.odometry
            << " odometry, " << r.bearings << " bearings";
  if (r.ambiguous_bearings) {
    std::cout << " of which " << r.ambiguous_bearings << " front/back ambiguous";
  }
  std::cout << ", " << r.csi << " CSI packets)\n";
  return 0;
}

}  // namespace viwid::tool
