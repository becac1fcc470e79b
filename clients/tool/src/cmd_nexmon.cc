// viwid nexmon [--listen HOST:PORT] [--cores MASK] [--streams MASK] [--chip CHIP]
//              [--endpoint URL | --config FILE | --runtime-dir DIR]
//
// The live bridge: nexmon_csi's UDP frames in, CsiPackets out to a daemon's
// input socket. Malformed frames and incomplete packets are counted, never
// fatal; the counts are printed every --stats-interval seconds and at exit
// (SIGINT / SIGTERM).
#include <chrono>
#include <cstdio>
#include <iostream>

#include "viwid/client/publisher.h"
#include "viwid/tool/args.h"
#include "viwid/tool/commands.h"
#include "viwid/tool/daemon_options.h"
#include "viwid/tool/nexmon_assembler.h"
#include "viwid/tool/nexmon_flags.h"
#include "viwid/tool/stop_signal.h"
#include "viwid/tool/udp_listener.h"

namespace viwid::tool {
namespace {

void PrintCounts(const char* when, const NexmonCounts& c, uint64_t sent, uint64_t not_sent) {
  std::printf("viwid nexmon: %s%s, sent %llu, not sent %llu\n", when, c.Summary().c_str(),
              static_cast<unsigned long long>(sent), static_cast<unsigned long long>(not_sent));
  if (!c.first_rejection.empty()) {
    std::printf("viwid nexmon: first rejected packet: %s\n", c.first_rejection.c_str());
  }
  std::fflush(stdout);
}

}  // namespace

int CmdNexmon(int argc, char** argv) {
  ArgParser p("nexmon", "[--listen HOST:PORT] [--cores MASK] [--endpoint URL | --config FILE]",
              "Receives nexmon_csi's CSI frames (UDP, port 5500) and sends one CsiPacket per\n"
              "WiFi frame to a daemon's input socket: the frames of its cores and spatial\n"
              "streams (one UDP frame each) assembled by MAC and sequence number, antenna i =\n"
              "the i-th core of --cores, timestamped with this machine's clock at arrival\n"
              "(the odometry must use the same clock), the AP named by its MAC. Frames that\n"
              "are not nexmon_csi's, packets that stay incomplete and packets the input\n"
              "checks refuse are counted, never fatal; so are packets the daemon does not\n"
              "take (the bridge never waits for it: the frames keep coming). The counts are\n"
              "printed every --stats-interval seconds and at SIGINT / SIGTERM, which stop it.");
  p.AddOption("listen", "HOST:PORT", "where to receive the frames (port 0: any free port)",
              "0.0.0.0:5500");
  AddNexmonOptions(p, "");
  p.AddOption("receiver-id", "ID", "CsiPacket.receiver_id (which array; \"\" = the default)");
  p.AddOption("group-timeout-ms", "MS",
              "give up a packet whose frames have not all arrived after this long", "50");
  p.AddOption("stats-interval", "S", "print the counts every S seconds (0: only at exit)", "10");
  AddDaemonOptions(p, "the daemon's input endpoint (default: the daemon's default)");
  if (!p.Parse(argc, argv)) {
    std::cout << p.Help();
    return 0;
  }
  NexmonAssemblyOptions ao;
  const NexmonChip chip = NexmonOptionsFrom(p, "", &ao);
  ao.receiver_id = p.Get("receiver-id");
  ao.max_group_span_ns = int64_t{p.GetInt("group-timeout-ms", 1, 10000)} * 1'000'000;
  const double stats_s = p.GetDouble("stats-interval");
  if (!(stats_s >= 0 && stats_s <= 86400)) throw UsageError("--stats-interval must be in 0..86400");

  const client::Endpoints eps = DaemonEndpoints(p);
  client::PublisherOptions po;
  po.socket = DaemonSocketOptions(p);
  client::Publisher pub(EndpointOr(p, eps.input), po);
  UdpListener udp(p.Get("listen"));
  NexmonAssembler assembler(ao);
  std::printf("viwid nexmon: listening on %s (cores 0x%02x = %d antennas, streams 0x%02x), "
              "sending to %s\n",
              udp.bound_address().c_str(), ao.core_mask, assembler.num_rx(), ao.stream_mask,
              EndpointOr(p, eps.input).c_str());
  std::fflush(stdout);

  // SIGINT/SIGTERM end the receive loop at once (the poll is interrupted).
  InstallStopSignals();
  std::vector<uint8_t> datagram;
  std::vector<v1::CsiPacket> packets;
  uint64_t sent = 0, not_sent = 0;
  int64_t t = 0, next_stats = 0;
  const int64_t stats_ns = static_cast<int64_t>(stats_s * 1e9);
  while (!StopRequested()) {
    packets.clear();
    if (udp.Receive(100, &datagram, &t)) {
      assembler.AddPayload(datagram.data(), datagram.size(), t, chip, &packets);
    } else {
      t = std::chrono::duration_cast<std::chrono::nanoseconds>(
              std::chrono::system_clock::now().time_since_epoch())
              .count();
      assembler.Expire(t);
    }
    for (const v1::CsiPacket& packet : packets) {
      // Never wait: a full queue (no daemon, or a slow one) costs this
      // packet, not the frames behind it in the UDP socket's buffer.
      if (pub.SendCsi(packet, 0)) {
        ++sent;
      } else {
        ++not_sent;
      }
    }
    if (stats_ns > 0 && t >= next_stats) {
      if (next_stats != 0) PrintCounts("", assembler.counts(), sent, not_sent);
      next_stats = t + stats_ns;
    }
  }
  assembler.Flush();
  PrintCounts("stopped: ", assembler.counts(), sent, not_sent);
  return 0;
}

}  // namespace viwid::tool
