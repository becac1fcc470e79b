// Array presets named after the hardware that produces the CSI, with the
// antennas in the order their CSI rows arrive in (antenna m = CSI row m of
// viwid.v1.CsiPacket, for nexmon_csi on an RT-AC86U the receive core m).
//
// Why presets and not only CUSTOM: the geometry's antenna order must match
// the CSI's row order exactly. The same 19 mm square with its antennas listed
// in another order gives bearings that are wrong everywhere (not offset, not
// mirrored: scrambled), with no error message. A preset for the hardware a
// user owns removes that trap. docs/from-your-robot.md has the table and a
// drawing of each order.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "viwid/csi/array_geometry.h"

namespace viwid::csi {

// WiROS (UCSD WCSNG, RT-AC86U + nexmon_csi) square array: 19 mm side, rows in
// WiROS's order (its antennas.md / generate_channel_files.py rx_position
// (0,0), (0,0.019), (-0.019,0), (-0.019,0.019) m), re-centred on the square's
// middle, h = 9.5 mm:
//   0: (+h, -h)   1: (+h, +h)   2: (-h, -h)   3: (-h, +h)
ArrayGeometry WirosSquare19mm();

// WiROS linear array: 4 antennas 26 mm apart along the array's y axis
// (broadside +x), in the RT-AC86U port order of WiROS's launch files
// (rx_position y = 0, 0.052, 0.026, 0.078 m), re-centred:
//   0: y = -39 mm   1: y = +13 mm   2: y = -13 mm   3: y = +39 mm
ArrayGeometry WirosLinear26mm();

// The same linear array wired in sequence (antennas.md's "normal 0,1,2,3"):
//   0: y = -39 mm   1: y = -13 mm   2: y = +13 mm   3: y = +39 mm
ArrayGeometry WirosLinear26mmSequential();

}  // namespace viwid::csi
