#!/usr/bin/python3
"""Subscribes to a viwid daemon's corrected poses and prints them, one line
each: sensor time [s], x y z [m], yaw [deg], flags, number of APs.

    PYTHONPATH=<build>/python /usr/bin/python3 print_poses.py [--endpoint URL | --runtime-dir DIR]
"""
import argparse
import math
import sys

import viwid
from viwid.v1 import estimates_pb2


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--endpoint", help="the daemon's publish endpoint")
    ap.add_argument("--runtime-dir", help="the daemon's runtime directory (viwidd --runtime_dir)")
    ap.add_argument("--count", type=int, default=0, help="stop after this many poses")
    args = ap.parse_args()
    endpoint = args.endpoint
    if endpoint is None and args.runtime_dir:
        endpoint = viwid.endpoints_in_runtime_dir(args.runtime_dir).publish
    n = 0
    with viwid.Subscriber(endpoint, topics=["pose"]) as sub:
        for _, pose in sub:
            p, q = pose.pose.position, pose.pose.orientation
            yaw = math.degrees(math.atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y ** 2 + q.z ** 2)))
            flags = [name for name, bit in estimates_pb2.PoseFlags.items()
                     if bit and pose.flags & bit]
            print("%.3f  %8.3f %8.3f %6.3f  yaw %7.2f  aps %d  %s"
                  % (pose.timestamp_ns * 1e-9, p.x, p.y, p.z, yaw, pose.num_aps,
                     ",".join(f.replace("POSE_FLAG_", "").lower() for f in flags)))
            sys.stdout.flush()
            n += 1
            if args.count and n >= args.count:
                return


if __name__ == "__main__":
    try:
        main()
    except KeyboardInterrupt:
        pass
