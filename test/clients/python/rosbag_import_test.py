#!/usr/bin/python3
"""`viwid import --rosbag` on bags written here through the real rosbag library
(Debian's python3-rosbag), with message classes built at run time from their
definitions (genpy), as no rf_msgs package exists in Debian.

The robot drives a circle (1.5 m radius, turning) past two APs; the CSI of
each packet is a plane wave on the default SQUARE_19MM array from the AP's
true bearing in the array frame (the frontend's steering convention,
docs/csi_frontend.md), with a random common phase and noise. Checks: the
recording's odometry is the bag's, exactly, from nav_msgs/Odometry and from
geometry_msgs/PoseStamped; the CSI arrives as written; the frontend's
bearings on the imported recording are within a few degrees of the geometry
(`viwid calibrate --detect-layout`); `viwid run` keeps the bag's Unix time
base and maps the APs; --list-topics; and the error cases. Run by ctest:
    rosbag_import_test.py <path to viwid>   (PYTHONPATH = <build>/python)
"""
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile
import unittest

import genpy
import genpy.dynamic
import numpy as np
import rosbag

from viwid.recording import RecordingReader

VIWID = None  # set from argv

SEP = "\n" + "=" * 80 + "\n"
HEADER = "MSG: std_msgs/Header\nuint32 seq\ntime stamp\nstring frame_id\n"
POSE = ("MSG: geometry_msgs/Pose\ngeometry_msgs/Point position\n"
        "geometry_msgs/Quaternion orientation\n" + SEP.lstrip("\n") +
        "MSG: geometry_msgs/Point\nfloat64 x\nfloat64 y\nfloat64 z\n" + SEP.lstrip("\n") +
        "MSG: geometry_msgs/Quaternion\nfloat64 x\nfloat64 y\nfloat64 z\nfloat64 w\n")
# rf_msgs/Wifi as WiROS defines it (github.com/ucsdwcsng/rf_msgs, msg/Wifi.msg).
WIFI_DEF = ("std_msgs/Header header\nuint8 ap_id\nuint8[] txmac\nuint8 chan\nuint32 n_sub\n"
            "uint8 n_rows\nuint8 n_cols\nuint8 bw\nuint8 mcs\nint32 rssi\nuint32 fc\n"
            "uint32 seq_num\nfloat64[] csi_real\nfloat64[] csi_imag\nstring rx_id\n"
            "uint32 msg_id" + SEP + HEADER)
ODOMETRY_DEF = ("std_msgs/Header header\nstring child_frame_id\n"
                "geometry_msgs/PoseWithCovariance pose\ngeometry_msgs/TwistWithCovariance twist"
                + SEP + HEADER + SEP.lstrip("\n") +
                "MSG: geometry_msgs/PoseWithCovariance\ngeometry_msgs/Pose pose\n"
                "float64[36] covariance" + SEP + POSE + SEP.lstrip("\n") +
                "MSG: geometry_msgs/TwistWithCovariance\ngeometry_msgs/Twist twist\n"
                "float64[36] covariance" + SEP +
                "MSG: geometry_msgs/Twist\ngeometry_msgs/Vector3 linear\n"
                "geometry_msgs/Vector3 angular" + SEP +
                "MSG: geometry_msgs/Vector3\nfloat64 x\nfloat64 y\nfloat64 z\n")
POSE_STAMPED_DEF = "std_msgs/Header header\ngeometry_msgs/Pose pose" + SEP + HEADER + SEP.lstrip(
    "\n") + POSE
STRING_DEF = "string data"


def message_class(type_name, definition):
    return genpy.dynamic.generate_dynamic(type_name, definition)[type_name]


Wifi = message_class("rf_msgs/Wifi", WIFI_DEF)
Odometry = message_class("nav_msgs/Odometry", ODOMETRY_DEF)
PoseStamped = message_class("geometry_msgs/PoseStamped", POSE_STAMPED_DEF)
String = message_class("std_msgs/String", STRING_DEF)

# The scene. Unix-time stamps, as a ROS robot records them.
T0_NS = 1_700_000_000_123_456_789
RATE_HZ = 20
DURATION_S = 60
RADIUS_M = 1.5
TURN_RAD_S = 0.25
APS = {"02:00:00:00:00:0a": (3.0, 1.0), "02:00:00:00:00:0b": (-2.5, 2.5)}
CHANNEL, F_CENTER_HZ, BW = 36, 5.18e9, 20
# VHT20 data tones: -28..28 without 0 and the pilots +-7, +-21.
TONES = [k for k in range(-28, 29) if k not in (0, 7, -7, 21, -21)]
H = 0.0095  # SQUARE_19MM, antenna m at (x, y): 0 (+h,+h), 1 (-h,+h), 2 (-h,-h), 3 (+h,-h)
ANTENNAS = [(H, H), (-H, H), (-H, -H), (H, -H)]
SNR_DB = 25.0


def pose_at(i):
    """Body pose i: on the circle, facing along it (yaw = phase + 90 deg)."""
    phase = TURN_RAD_S * i / RATE_HZ
    yaw = phase + math.pi / 2
    return (RADIUS_M * math.cos(phase), RADIUS_M * math.sin(phase), yaw)


def t_ns_at(i):
    return T0_NS + i * 10**9 // RATE_HZ


def plane_wave_csi(theta, rng):
    """[tones, 4 rx, 1 tx]: exp(+j 2 pi f/c (x cos th + y sin th)) per antenna,
    a random common phase, complex noise at SNR_DB."""
    f = F_CENTER_HZ + np.asarray(TONES) * 312.5e3
    xy = np.asarray(ANTENNAS)
    proj = xy[:, 0] * math.cos(theta) + xy[:, 1] * math.sin(theta)
    h = np.exp(1j * 2 * np.pi * np.outer(f, proj) / 299792458.0)
    h *= np.exp(1j * rng.uniform(0, 2 * np.pi))
    sigma = 10 ** (-SNR_DB / 20) / math.sqrt(2)
    h += sigma * (rng.standard_normal(h.shape) + 1j * rng.standard_normal(h.shape))
    return h[:, :, None]


def stamp(t_ns):
    return genpy.Time(t_ns // 10**9, t_ns % 10**9)


def set_pose(p, x, y, yaw):
    p.position.x, p.position.y, p.position.z = x, y, 0.0
    p.orientation.z, p.orientation.w = math.sin(yaw / 2), math.cos(yaw / 2)


def write_bag(path, odometry="odometry", bad_csi_every=0, compression="none", unstamped_csi=False):
    """The scene as a bag: /odom (nav_msgs/Odometry) or /pose
    (geometry_msgs/PoseStamped), /wifi/csi (rf_msgs/Wifi, one packet per AP
    per odometry step, 10 ms after it), /chatter (std_msgs/String).
    bad_csi_every = k: every k-th CSI message's arrays are one value short;
    unstamped_csi: the CSI's header stamps are 0 (the bag's time is the same).
    Returns (poses [(t_ns, x, y, yaw)], csi [(t_ns, mac, H)])."""
    rng = np.random.default_rng(7)
    poses, csi = [], []
    with rosbag.Bag(path, "w", compression=compression) as bag:
        bag.write("/chatter", String(data="hello"), t=stamp(T0_NS))
        for i in range(DURATION_S * RATE_HZ):
            t = t_ns_at(i)
            x, y, yaw = pose_at(i)
            if odometry == "odometry":
                m = Odometry()
                m.header.frame_id, m.child_frame_id = "odom", "base_link"
                set_pose(m.pose.pose, x, y, yaw)
                topic = "/odom"
            else:
                m = PoseStamped()
                m.header.frame_id = "odom"
                set_pose(m.pose, x, y, yaw)
                topic = "/pose"
            m.header.seq, m.header.stamp = i, stamp(t)
            bag.write(topic, m, t=stamp(t))
            poses.append((t, x, y, yaw))
            for k, (mac, (ax, ay)) in enumerate(sorted(APS.items())):
                tc = t + 10_000_000 + k * 1_000_000
                h = plane_wave_csi(math.atan2(ay - y, ax - x) - yaw, rng)
                w = Wifi()
                w.header.seq = i * len(APS) + k
                w.header.stamp = stamp(0 if unstamped_csi else tc)
                w.ap_id, w.txmac = 0, bytes(int(b, 16) for b in mac.split(":"))
                w.chan, w.bw, w.rssi, w.seq_num = CHANNEL, BW, -50 - k, i
                w.n_sub, w.n_rows, w.n_cols = h.shape
                # WiROS's Fortran order: subcarrier fastest, then rx, then tx.
                w.csi_real = h.real.flatten(order="F").tolist()
                w.csi_imag = h.imag.flatten(order="F").tolist()
                n_wifi = i * len(APS) + k
                if bad_csi_every and n_wifi % bad_csi_every == 0:
                    w.csi_real = w.csi_real[:-1]
                else:
                    csi.append((tc, mac, h))
                bag.write("/wifi/csi", w, t=stamp(tc))
    return poses, csi


def viwid(*args, env=None, check=True):
    r = subprocess.run([VIWID] + [str(a) for a in args], capture_output=True, text=True, env=env)
    if check and r.returncode != 0:
        raise AssertionError("viwid %s failed (%d):\n%s%s"
                             % (" ".join(map(str, args)), r.returncode, r.stdout, r.stderr))
    return r


def read_recording(path):
    reader = RecordingReader(path)
    try:
        return reader.header, list(reader)
    finally:
        reader.close()


def yaw_of(q):
    return math.atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y * q.y + q.z * q.z))


def angle_diff(a, b):
    return abs((a - b + math.pi) % (2 * math.pi) - math.pi)


class RosbagImportTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.dir = tempfile.mkdtemp(prefix="viwid-rosbag-test-")
        cls.bag = os.path.join(cls.dir, "odometry.bag")
        cls.poses, cls.csi = write_bag(cls.bag)
        cls.rec = os.path.join(cls.dir, "odometry.viwidrec")
        cls.import_out = viwid("import", "--rosbag", cls.bag, "--output", cls.rec)

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.dir)

    def path(self, name):
        return os.path.join(self.dir, name)

    def check_odometry(self, envs):
        odo = [e.odometry for e in envs if e.WhichOneof("payload") == "odometry"]
        self.assertEqual(len(odo), len(self.poses))
        for o, (t, x, y, yaw) in zip(odo, self.poses):
            self.assertEqual(o.timestamp_ns, t)  # the header stamp, ns exact
            self.assertAlmostEqual(o.pose.position.x, x, places=12)
            self.assertAlmostEqual(o.pose.position.y, y, places=12)
            self.assertAlmostEqual(angle_diff(yaw_of(o.pose.orientation), yaw), 0.0, places=9)

    def test_odometry_from_nav_msgs_odometry_is_the_bags(self):
        header, envs = read_recording(self.rec)
        self.check_odometry(envs)
        self.assertEqual(header.metadata["rosbag"], self.bag)
        self.assertIn("imported from " + self.bag, header.description)
        self.assertIn("1200 odometry", self.import_out.stdout)
        self.assertIn("2400 CSI packets", self.import_out.stdout)

    def test_odometry_from_geometry_msgs_pose_stamped_is_the_bags(self):
        bag = self.path("pose.bag")
        write_bag(bag, odometry="pose", compression="bz2")  # and a compressed bag
        rec = self.path("pose.viwidrec")
        viwid("import", "--rosbag", bag, "--output", rec)
        self.check_odometry(read_recording(rec)[1])

    def test_csi_arrives_as_written(self):
        got = [e.csi for e in read_recording(self.rec)[1] if e.WhichOneof("payload") == "csi"]
        self.assertEqual(len(got), len(self.csi))
        for c, (t, mac, h) in zip(got, self.csi):
            self.assertEqual(c.timestamp_ns, t)
            self.assertEqual(c.transmitter_mac, mac)
            self.assertEqual((c.channel, c.num_rx, c.num_tx), (CHANNEL, 4, 1))
            # Wire order: subcarrier-major, then rx, then tx; float32 pairs.
            v = np.asarray(c.csi, dtype=np.float64).reshape(-1, 2)
            want = h.reshape(-1)
            np.testing.assert_allclose(v[:, 0], want.real, atol=1e-6)
            np.testing.assert_allclose(v[:, 1], want.imag, atol=1e-6)

    def test_frontend_bearings_match_the_geometry(self):
        gt, aps = self.path("gt.tum"), self.path("aps.csv")
        with open(gt, "w") as f:
            for t, x, y, yaw in self.poses:
                f.write("%d.%09d %r %r 0 0 0 %r %r\n" % (t // 10**9, t % 10**9, x, y,
                                                        math.sin(yaw / 2), math.cos(yaw / 2)))
        with open(aps, "w") as f:
            f.write("ap_id,x,y,z\n")
            for mac, (x, y) in sorted(APS.items()):
                f.write("%s,%r,%r,0\n" % (mac, x, y))
        r = viwid("calibrate", self.rec, "--detect-layout", "--groundtruth", gt,
                  "--aps-truth", aps, "--output", self.path("array.textproto"))
        m = re.search(r"configured .*\(SQUARE_19MM\)\s+median\s+([0-9.]+) deg, p90\s+([0-9.]+)",
                      r.stdout)
        self.assertIsNotNone(m, r.stdout)
        median, p90 = float(m.group(1)), float(m.group(2))
        print("frontend bearing error on the imported bag: median %.2f deg, p90 %.2f deg"
              % (median, p90))
        self.assertLess(median, 3.0)
        self.assertLess(p90, 6.0)

    def test_run_keeps_the_bags_time_base_and_maps_the_aps(self):
        est, amap = self.path("est.tum"), self.path("map.csv")
        viwid("run", self.rec, "--output", est, "--map-output", amap)
        with open(est) as f:
            times = [l.split()[0] for l in f if l.strip() and not l.startswith("#")]
        self.assertEqual(len(times), len(self.poses))
        self.assertEqual(times[0], "%d.%09d" % (T0_NS // 10**9, T0_NS % 10**9))
        with open(amap) as f:
            rows = [l.strip().split(",") for l in f if l.strip()][1:]
        found = {r[0]: (float(r[1]), float(r[2])) for r in rows}
        self.assertEqual(set(found), set(APS))
        for mac, (x, y) in APS.items():
            err = math.hypot(found[mac][0] - x, found[mac][1] - y)
            print("AP %s mapped %.2f m from the truth" % (mac, err))
            self.assertLess(err, 0.3, mac)

    def test_list_topics_names_types_and_counts(self):
        out = viwid("import", "--rosbag", self.bag, "--list-topics").stdout
        lines = {l.split()[0]: l.split()[1:] for l in out.splitlines()[1:]}
        self.assertEqual(lines["/odom"][:3], ["nav_msgs/Odometry", "1200", "--odometry-topic"])
        self.assertEqual(lines["/wifi/csi"][:3], ["rf_msgs/Wifi", "2400", "--csi-topic"])
        self.assertEqual(lines["/chatter"], ["std_msgs/String", "1"])

    def test_topics_chosen_by_flag_and_checked(self):
        rec = self.path("odo_only.viwidrec")
        r = viwid("import", "--rosbag", self.bag, "--odometry-topic", "/odom",
                  "--csi-topic", "/odom", "--output", rec, check=False)
        self.assertNotEqual(r.returncode, 0)
        self.assertIn("/odom (--csi-topic) holds nav_msgs/Odometry, not rf_msgs/Wifi", r.stderr)
        r = viwid("import", "--rosbag", self.bag, "--odometry-topic", "/nowhere",
                  "--output", rec, check=False)
        self.assertNotEqual(r.returncode, 0)
        self.assertIn("topic /nowhere (--odometry-topic) is not in the bag", r.stderr)
        self.assertIn("/wifi/csi", r.stderr)  # the topics it has
        r = viwid("import", "--rosbag", self.bag, "--odometry-topic", "/chatter",
                  "--output", rec, check=False)
        self.assertIn("holds std_msgs/String, not nav_msgs/Odometry or geometry_msgs/PoseStamped",
                      r.stderr)
        self.assertFalse(os.path.exists(rec))

    def test_unstamped_csi_takes_the_bags_time_and_is_counted(self):
        bag, rec = self.path("unstamped.bag"), self.path("unstamped.viwidrec")
        _, csi = write_bag(bag, unstamped_csi=True)
        r = viwid("import", "--rosbag", bag, "--output", rec)
        self.assertIn("2400 message(s) with a header stamp of 0: the bag's receive time used",
                      r.stderr)
        got = [e.csi for e in read_recording(rec)[1] if e.WhichOneof("payload") == "csi"]
        self.assertEqual([c.timestamp_ns for c in got], [t for t, _, _ in csi])

    def test_another_rf_msgs_version_without_a_field_is_refused_naming_it(self):
        bag, rec = self.path("old_wifi.bag"), self.path("old_wifi.viwidrec")
        old = message_class("rf_msgs/Wifi", WIFI_DEF.replace("uint8 n_cols\n", ""))
        with rosbag.Bag(bag, "w") as b:
            m = PoseStamped()
            m.header.stamp = stamp(T0_NS)
            m.pose.orientation.w = 1.0
            b.write("/pose", m, t=m.header.stamp)
            w = old()
            w.header.stamp = stamp(T0_NS)
            b.write("/csi", w, t=w.header.stamp)
        r = viwid("import", "--rosbag", bag, "--output", rec, check=False)
        self.assertNotEqual(r.returncode, 0)
        self.assertIn("/csi: this rf_msgs/Wifi has no field n_cols (another version of rf_msgs?)",
                      r.stderr)

    def test_several_odometry_topics_need_a_choice(self):
        bag, rec = self.path("two_odometry.bag"), self.path("two_odometry.viwidrec")
        with rosbag.Bag(bag, "w") as b:
            for topic, cls in (("/odom", Odometry), ("/pose", PoseStamped)):
                m = cls()
                m.header.stamp = stamp(T0_NS)
                b.write(topic, m, t=m.header.stamp)
        r = viwid("import", "--rosbag", bag, "--output", rec, check=False)
        self.assertNotEqual(r.returncode, 0)
        self.assertIn("several odometry topics (/odom, /pose): choose one with --odometry-topic",
                      r.stderr)

    def test_malformed_csi_messages_are_skipped_and_counted(self):
        bag, rec = self.path("bad_csi.bag"), self.path("bad_csi.viwidrec")
        _, csi = write_bag(bag, bad_csi_every=10)
        r = viwid("import", "--rosbag", bag, "--output", rec)
        self.assertIn("240 CSI message(s) whose csi_real/csi_imag do not hold", r.stderr)
        got = [e for e in read_recording(rec)[1] if e.WhichOneof("payload") == "csi"]
        self.assertEqual(len(got), len(csi))
        self.assertEqual(len(got), 2160)

    def test_an_unknown_csi_layout_names_the_bag_and_leaves_no_temporary_files(self):
        bag, rec = self.path("odd_layout.bag"), self.path("odd_layout.viwidrec")
        with rosbag.Bag(bag, "w") as b:
            for i in range(3):
                m = PoseStamped()
                m.header.stamp = stamp(t_ns_at(i))
                m.pose.orientation.w = 1.0
                b.write("/pose", m, t=m.header.stamp)
            w = Wifi()
            w.header.stamp, w.txmac, w.chan, w.bw = stamp(t_ns_at(1)), b"\x02\0\0\0\0\x0c", 36, 20
            w.n_sub, w.n_rows, w.n_cols = 60, 4, 1
            w.csi_real = w.csi_imag = [1.0] * 240
            b.write("/csi", w, t=w.header.stamp)
        tmp = self.path("tmp")
        os.mkdir(tmp)
        r = viwid("import", "--rosbag", bag, "--output", rec, check=False,
                  env=dict(os.environ, TMPDIR=tmp))
        self.assertNotEqual(r.returncode, 0)
        self.assertIn(bag + ":csi-0.npz: 60 subcarriers is not a known layout", r.stderr)
        self.assertNotIn(tmp, r.stderr)
        self.assertEqual(os.listdir(tmp), [])
        self.assertFalse(os.path.exists(rec))

    def test_a_damaged_bag_is_refused_clearly(self):
        cut, junk = self.path("cut.bag"), self.path("junk.bag")
        with open(self.bag, "rb") as f:
            data = f.read()
        with open(cut, "wb") as f:
            f.write(data[: len(data) // 2])
        with open(junk, "wb") as f:
            f.write(bytes(range(256)) * 40)
        for bag, why in ((cut, "the bag has no index"), (junk, "not a readable ROS bag")):
            rec = bag + ".viwidrec"
            r = viwid("import", "--rosbag", bag, "--output", rec, check=False)
            self.assertNotEqual(r.returncode, 0, bag)
            self.assertIn("viwid import: %s: %s" % (bag, why), r.stderr)
            self.assertFalse(os.path.exists(rec))
        r = viwid("import", "--rosbag", self.path("absent.bag"), "--list-topics", check=False)
        self.assertNotEqual(r.returncode, 0)
        self.assertIn("absent.bag: no such file", r.stderr)

    def test_without_python3_rosbag_the_error_says_what_to_install(self):
        # A python3 for which `import rosbag` fails, as on a machine without the package.
        wrapper = self.path("python-without-rosbag")
        with open(wrapper, "w") as f:
            f.write("#!/bin/sh\nexec /usr/bin/python3 -c 'import runpy, sys; "
                    "sys.modules[\"rosbag\"] = None; sys.argv = sys.argv[1:]; "
                    "runpy.run_path(sys.argv[0], run_name=\"__main__\")' \"$@\"\n")
        os.chmod(wrapper, 0o755)
        env = dict(os.environ, VIWID_PYTHON=wrapper)
        r = viwid("import", "--rosbag", self.bag, "--output", self.path("x.viwidrec"),
                  env=env, check=False)
        self.assertNotEqual(r.returncode, 0)
        self.assertIn("apt-get install python3-rosbag", r.stderr)


if __name__ == "__main__":
    VIWID = sys.argv.pop(1)
    unittest.main(verbosity=2)
