"""ROS 1 bags into the plain files `viwid import` reads (run by `viwid import --rosbag`).

    python3 -m viwid.rosbag_import B.bag --list-topics
    python3 -m viwid.rosbag_import B.bag --output-dir DIR [--csi-topic T ...] [--odometry-topic T]

Reads the bag with Debian's python3-rosbag. No message package is needed:
rosbag keeps every connection's full message definition in the bag and
builds the message classes from it at run time (genpy), so rf_msgs/Wifi,
nav_msgs/Odometry and geometry_msgs/PoseStamped read on a machine without
ROS. Writes into DIR:

  odometry.tum   one line 't x y z qx qy qz qw' per odometry message
                 (header stamp, odom <- body), nanoseconds exact
  csi-N.npz      the rf_msgs/Wifi messages of one transmitter, channel,
                 bandwidth and CSI shape, in the WiROS .npz layout of
                 `viwid import --csi`: H complex64 [packets, n_sub, n_rows,
                 n_cols], t int64 ns, rssi, mac, chan, bw

Times are the messages' header stamps (Unix time, as ROS records them); a
stamp of exactly 0 (a driver that does not stamp) falls back to the time the
bag recorded the message, and is counted.

Exit status: 0 done, 2 the bag or a topic is unusable (message on stderr),
3 python3-rosbag is not installed.
"""

import argparse
import math
import os
import sys

WIFI_TYPE = "rf_msgs/Wifi"
ODOMETRY_TYPES = ("nav_msgs/Odometry", "geometry_msgs/PoseStamped")

EXIT_INPUT = 2
EXIT_NO_ROSBAG = 3


class BagError(Exception):
    """The bag, a topic or a message cannot be used; the text says why."""


def _open(path):
    try:
        import rosbag  # noqa: F401  (Debian: python3-rosbag)
    except ImportError as e:
        print("viwid import: --rosbag needs Debian's python3-rosbag "
              "(apt-get install python3-rosbag): %s" % e, file=sys.stderr)
        sys.exit(EXIT_NO_ROSBAG)
    if not os.path.isfile(path):
        raise BagError("no such file")
    try:
        return rosbag.Bag(path, "r")
    except rosbag.ROSBagUnindexedException:
        raise BagError("the bag has no index (a recording cut short?); "
                       "`rosbag reindex` may repair it")
    except Exception as e:  # ROSBagException, ROSBagFormatException, struct/OS errors
        raise BagError("not a readable ROS bag: %s" % e)


def topics_of(bag):
    """{topic: (type, message count)}."""
    _, topics = bag.get_type_and_topic_info()
    return {name: (info.msg_type, info.message_count) for name, info in topics.items()}


def list_topics(bag, out=sys.stdout):
    topics = topics_of(bag)
    width = max([len(t) for t in topics] + [5])
    print("%-*s  %-28s %8s  %s" % (width, "topic", "type", "messages", "use"), file=out)
    for name in sorted(topics):
        kind, count = topics[name]
        use = ("--csi-topic" if kind == WIFI_TYPE
               else "--odometry-topic" if kind in ODOMETRY_TYPES else "")
        print(("%-*s  %-28s %8d  %s" % (width, name, kind, count, use)).rstrip(), file=out)


def _check_topic(topics, name, types, flag):
    if name not in topics:
        raise BagError("topic %s (%s) is not in the bag; its topics: %s"
                       % (name, flag, ", ".join(sorted(topics)) or "none"))
    if topics[name][0] not in types:
        raise BagError("topic %s (%s) holds %s, not %s"
                       % (name, flag, topics[name][0], " or ".join(types)))


def choose_topics(topics, csi_topics, odometry_topic):
    """The CSI topics and the one odometry topic: given by flag (checked), or
    every rf_msgs/Wifi topic and the only odometry-typed topic."""
    if odometry_topic:
        _check_topic(topics, odometry_topic, ODOMETRY_TYPES, "--odometry-topic")
    else:
        found = sorted(t for t, (k, _) in topics.items() if k in ODOMETRY_TYPES)
        if not found:
            raise BagError("no odometry in the bag (no topic of type %s)"
                           % " or ".join(ODOMETRY_TYPES))
        if len(found) > 1:
            raise BagError("several odometry topics (%s): choose one with --odometry-topic"
                           % ", ".join(found))
        odometry_topic = found[0]
    if csi_topics:
        for t in csi_topics:
            _check_topic(topics, t, (WIFI_TYPE,), "--csi-topic")
    else:
        csi_topics = sorted(t for t, (k, _) in topics.items() if k == WIFI_TYPE)
    return list(csi_topics), odometry_topic


def _stamp_ns(msg, bag_time, counts):
    s = msg.header.stamp
    ns = int(s.secs) * 10**9 + int(s.nsecs)
    if ns == 0:
        counts["unstamped"] = counts.get("unstamped", 0) + 1
        ns = int(bag_time.secs) * 10**9 + int(bag_time.nsecs)
    return ns


def _pose_of(msg, kind):
    return msg.pose.pose if kind == "nav_msgs/Odometry" else msg.pose


def _tum_line(t_ns, pose):
    p, q = pose.position, pose.orientation
    v = (p.x, p.y, p.z, q.x, q.y, q.z, q.w)
    if not all(math.isfinite(x) for x in v):
        return None
    n = math.sqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w)
    if abs(n - 1.0) > 1e-2:  # what `viwid import` accepts
        return None
    return "%d.%09d %s\n" % (t_ns // 10**9, t_ns % 10**9, " ".join(repr(float(x)) for x in v))


def write_odometry(bag, topic, kind, path, counts):
    n = 0
    with open(path, "w") as f:
        f.write("# %s (%s) from %s\n" % (topic, kind, bag.filename))
        for _, msg, t in bag.read_messages(topics=[topic]):
            line = _tum_line(_stamp_ns(msg, t, counts), _pose_of(msg, kind))
            if line is None:
                counts["bad_pose"] = counts.get("bad_pose", 0) + 1
                continue
            f.write(line)
            n += 1
    return n


def mac_of(msg):
    """The transmitter's identity: txmac (6 bytes, WiROS's uint8[]) as
    aa:bb:cc:dd:ee:ff; other lengths as hex; none: 'ap<ap_id>'."""
    mac = msg.txmac
    if isinstance(mac, str):
        mac = mac.encode("latin-1")
    mac = bytes(mac)
    if mac:
        return ":".join("%02x" % b for b in mac)
    return "ap%d" % int(msg.ap_id)


# What the reader uses of rf_msgs/Wifi; a bag from another version of the
# message without one of them is refused naming it.
WIFI_FIELDS = ("header", "ap_id", "txmac", "chan", "n_sub", "n_rows", "n_cols", "bw", "rssi",
               "csi_real", "csi_imag")


def check_wifi_fields(msg, topic):
    missing = [f for f in WIFI_FIELDS if not hasattr(msg, f)]
    if missing:
        raise BagError("%s: this rf_msgs/Wifi has no field %s (another version of rf_msgs?)"
                       % (topic, ", ".join(missing)))


def csi_of(msg, np):
    """H [n_sub, n_rows, n_cols] of one message, or None if its arrays do not
    match its dimensions. WiROS stores csi_real/csi_imag in Fortran order
    (subcarrier fastest, then row, then column; rf_msgs' README)."""
    shape = (int(msg.n_sub), int(msg.n_rows), int(msg.n_cols))
    size = shape[0] * shape[1] * shape[2]
    if size == 0 or len(msg.csi_real) != size or len(msg.csi_imag) != size:
        return None
    re = np.asarray(msg.csi_real, dtype=np.float64).reshape(shape, order="F")
    im = np.asarray(msg.csi_imag, dtype=np.float64).reshape(shape, order="F")
    # C order: numpy would keep the Fortran layout, which `viwid import` refuses.
    return (re + 1j * im).astype(np.complex64, order="C")


def write_csi(bag, topics, out_dir, counts):
    """One .npz per (transmitter, channel, bandwidth, CSI shape); returns
    [(file, packets, mac, chan, bw)]."""
    import numpy as np
    groups = {}
    for topic, msg, t in bag.read_messages(topics=topics):
        check_wifi_fields(msg, topic)
        h = csi_of(msg, np)
        if h is None:
            counts["bad_csi"] = counts.get("bad_csi", 0) + 1
            continue
        key = (mac_of(msg), int(msg.chan), int(msg.bw), h.shape)
        g = groups.setdefault(key, ([], [], []))
        g[0].append(h)
        g[1].append(_stamp_ns(msg, t, counts))
        g[2].append(float(msg.rssi))
    files = []
    for i, (key, (hs, ts, rssi)) in enumerate(sorted(groups.items(), key=lambda kv: kv[0][:3])):
        mac, chan, bw, _ = key
        path = os.path.join(out_dir, "csi-%d.npz" % i)
        np.savez(path, H=np.ascontiguousarray(np.stack(hs)), t=np.asarray(ts, dtype=np.int64),
                 rssi=np.asarray(rssi, dtype=np.float64), mac=np.asarray([mac]),
                 chan=np.asarray([chan], dtype=np.int64), bw=np.asarray([bw], dtype=np.int64))
        files.append((path, len(ts), mac, chan, bw))
    return files


def convert(bag, out_dir, csi_topics=None, odometry_topic=None):
    """Writes odometry.tum and csi-N.npz into out_dir; returns a summary dict."""
    topics = topics_of(bag)
    csi_topics, odometry_topic = choose_topics(topics, csi_topics, odometry_topic)
    counts = {}
    kind = topics[odometry_topic][0]
    try:
        poses = write_odometry(bag, odometry_topic, kind,
                               os.path.join(out_dir, "odometry.tum"), counts)
        csi = write_csi(bag, csi_topics, out_dir, counts) if csi_topics else []
    except BagError:
        raise
    except Exception as e:  # genpy.DeserializationError, ROSBagException, struct errors
        raise BagError("a message does not read (a damaged bag?): %s: %s"
                       % (type(e).__name__, e))
    if poses == 0:
        raise BagError("no usable pose on %s" % odometry_topic)
    return {"odometry_topic": odometry_topic, "odometry_type": kind, "poses": poses,
            "csi_topics": csi_topics, "csi_files": csi, "counts": counts}


def _report(bag_path, s):
    c = s["counts"]
    if c.get("bad_pose"):
        print("viwid import: warning: %s: %d pose(s) on %s with a non-finite value or a "
              "quaternion of norm != 1 skipped" % (bag_path, c["bad_pose"], s["odometry_topic"]),
              file=sys.stderr)
    if c.get("bad_csi"):
        print("viwid import: warning: %s: %d CSI message(s) whose csi_real/csi_imag do not "
              "hold n_sub x n_rows x n_cols values skipped" % (bag_path, c["bad_csi"]),
              file=sys.stderr)
    if c.get("unstamped"):
        print("viwid import: warning: %s: %d message(s) with a header stamp of 0: the bag's "
              "receive time used" % (bag_path, c["unstamped"]), file=sys.stderr)
    packets = sum(f[1] for f in s["csi_files"])
    print("%s: odometry %s (%s) %d poses; CSI %s %d packets from %d transmitter/channel "
          "group(s)" % (bag_path, s["odometry_topic"], s["odometry_type"], s["poses"],
                        ",".join(s["csi_topics"]) or "(none)", packets, len(s["csi_files"])))


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python3 -m viwid.rosbag_import",
                                 description="ROS bag -> odometry.tum + csi-N.npz")
    ap.add_argument("bag")
    ap.add_argument("--list-topics", action="store_true")
    ap.add_argument("--output-dir")
    ap.add_argument("--csi-topic", action="append", default=[])
    ap.add_argument("--odometry-topic")
    a = ap.parse_args(argv)
    try:
        bag = _open(a.bag)
        with bag:
            if a.list_topics:
                list_topics(bag)
                return 0
            if not a.output_dir:
                ap.error("--output-dir is required")
            _report(a.bag, convert(bag, a.output_dir, a.csi_topic, a.odometry_topic))
    except BagError as e:
        print("viwid import: %s: %s" % (a.bag, e), file=sys.stderr)
        return EXIT_INPUT
    return 0


if __name__ == "__main__":
    sys.exit(main())
