#!/usr/bin/python3
"""Python client against a real viwidd: start the built daemon on ipc
endpoints in a temporary directory, publish odometry, receive the poses back,
use the control socket. Run by ctest:
    client_test.py <path to viwidd>   (PYTHONPATH = <build>/python)
"""
import math
import os
import shutil
import subprocess
import sys
import tempfile
import time
import unittest

import viwid
from viwidd_process import Viwidd
from viwid.v1 import envelope_pb2

VIWIDD = None  # set from argv


class DaemonTest(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.mkdtemp(prefix="viwid-pytest-")
        self.run_dir = os.path.join(self.dir, "run")
        self.daemon = Viwidd(VIWIDD, self.dir, ["--runtime_dir=" + self.run_dir,
                                               "--state_dir=" + os.path.join(self.dir, "state")])
        self.eps = viwid.endpoints_in_runtime_dir(self.run_dir)
        with viwid.ControlClient(self.eps.control, timeout_ms=300, attempts=1) as probe:
            self.daemon.wait_ready(probe.status)
        self.control = viwid.ControlClient(self.eps.control, timeout_ms=3000)

    def tearDown(self):
        self.control.close()
        self.daemon.stop()
        shutil.rmtree(self.dir, ignore_errors=True)

    def _live_subscriber(self, topics):
        sub = viwid.Subscriber(self.eps.publish, topics=list(topics) + ["status"])
        # The daemon publishes its status every second: once one arrives the
        # subscription is live and no pose will be missed.
        deadline = time.time() + 5
        while time.time() < deadline:
            m = sub.receive(200)
            if m and m[0] == "status":
                return sub
        self.fail("no status message from the daemon")

    def test_publish_odometry_receive_poses(self):
        sub = self._live_subscriber(["pose"])
        t0 = 1700000000 * 10**9
        n = 200
        sent = {}
        with viwid.Publisher(self.eps.input) as pub:
            for i in range(n):
                t = t0 + i * 50 * 10**6  # 20 Hz
                yaw = 0.01 * i
                odo = viwid.make_odometry(t, 0.05 * i, 0.02 * i, 0.0,
                                          qz=math.sin(yaw / 2), qw=math.cos(yaw / 2))
                self.assertTrue(pub.send_odometry(odo, timeout_ms=1000))
                sent[t] = (0.05 * i, 0.02 * i)
        got = {}
        deadline = time.time() + 10  # generous: CI machines are busy
        while len(got) < n and time.time() < deadline:
            m = sub.receive(200)
            if m and m[0] == "pose":
                got[m[1].timestamp_ns] = m[1]
        sub.close()
        self.assertEqual(len(got), n, "poses received for %d of %d odometry messages" % (len(got), n))
        self.assertEqual(set(got), set(sent))
        for t, pose in got.items():
            # No APs: the correction is the identity, the pose is the odometry.
            x, y, *_ = viwid.pose_to_tuple(pose.pose)
            self.assertAlmostEqual(x, sent[t][0], places=6)
            self.assertAlmostEqual(y, sent[t][1], places=6)
            self.assertAlmostEqual(viwid.pose_to_tuple(pose.odometry)[0], sent[t][0], places=6)
        status = self.control.status()
        self.assertEqual(status.received["odometry"], n)

    def test_control_requests(self):
        status = self.control.status()
        self.assertTrue(status.version)
        self.assertGreaterEqual(status.uptime_s, 0)
        ap_map = self.control.get_map()
        self.assertEqual(len(ap_map.aps), 0)
        path = os.path.join(self.dir, "state", "saved.map")
        self.assertEqual(self.control.save_map("saved.map"), path)
        self.assertTrue(os.path.exists(path))
        self.assertEqual(self.control.load_map(path), path)
        self.control.reset(keep_map=False)
        with self.assertRaises(viwid.ControlError):
            self.control.load_map("missing.map")
        with self.assertRaises(viwid.ControlError):  # outside the state directory
            self.control.save_map(os.path.join(self.dir, "outside.map"))
        self.assertFalse(os.path.exists(os.path.join(self.dir, "outside.map")))

    def test_bad_input_is_counted_not_fatal(self):
        with viwid.Publisher(self.eps.input) as pub:
            pub.send_bytes(b"\xff\x00 definitely not an envelope")
            bad = viwid.make_odometry(1700000000 * 10**9, float("nan"), 0.0)
            pub.send_odometry(bad)
        deadline = time.time() + 5
        while time.time() < deadline:
            rejected = self.control.status().rejected
            if sum(rejected.values()) >= 2:
                break
            time.sleep(0.05)
        self.assertGreaterEqual(sum(rejected.values()), 2, dict(rejected))
        self.assertTrue(self.daemon.running(), "the daemon died")


class NoDaemonTest(unittest.TestCase):
    def test_lazy_pirate_gives_up_with_an_error(self):
        d = tempfile.mkdtemp(prefix="viwid-pytest-")
        try:
            c = viwid.ControlClient("ipc://%s/none.sock" % d, timeout_ms=100, attempts=2)
            t = time.time()
            with self.assertRaises(viwid.ControlError):
                c.status()
            self.assertLess(time.time() - t, 5)
            c.close()
        finally:
            shutil.rmtree(d)

    def test_endpoint_rule(self):
        from viwid.endpoints import resolve_runtime_dir
        self.assertEqual(resolve_runtime_dir("/x", {"RUNTIME_DIRECTORY": "/y"}), "/x")
        self.assertEqual(resolve_runtime_dir("", {"RUNTIME_DIRECTORY": "/y:/z"}), "/y")
        self.assertEqual(resolve_runtime_dir("", {"RUNTIME_DIRECTORY": "", "XDG_RUNTIME_DIR": "/r"}),
                         "/r/viwid")
        self.assertEqual(resolve_runtime_dir("", {}), "/tmp/viwid-%d" % os.getuid())
        self.assertEqual(viwid.endpoints_in_runtime_dir("/d").control, "ipc:///d/control.sock")

    def test_recording_round_trip(self):
        d = tempfile.mkdtemp(prefix="viwid-pytest-")
        try:
            path = os.path.join(d, "r.viwidrec")
            with viwid.RecordingWriter(path) as w:
                for i in range(5):
                    e = envelope_pb2.Envelope()
                    e.odometry.CopyFrom(viwid.make_odometry(10**18 + i, i, 0))
                    w.append(e)
            with viwid.RecordingReader(path) as r:
                got = [e.odometry.timestamp_ns for e in r]
            self.assertEqual(got, [10**18 + i for i in range(5)])
            with open(path, "r+b") as f:  # flip a byte in the last record
                f.seek(-3, 2)
                b = f.read(1)
                f.seek(-3, 2)
                f.write(bytes([b[0] ^ 0xFF]))
            with self.assertRaises(ValueError):
                with viwid.RecordingReader(path) as r:
                    list(r)
        finally:
            shutil.rmtree(d)

    def test_recording_damage_is_always_a_value_error(self):
        from viwid.recording import _varint
        from viwid.v1 import recording_pb2
        d = tempfile.mkdtemp(prefix="viwid-pytest-")
        try:
            path = os.path.join(d, "r.viwidrec")
            with viwid.RecordingWriter(path) as w:
                e = envelope_pb2.Envelope()
                e.odometry.CopyFrom(viwid.make_odometry(10**18, 1, 0))
                w.append(e)
            with open(path, "ab") as f:  # a Record whose only field is cut short
                f.write(_varint(4) + b"\x0a\x05ab")
            got = []
            with self.assertRaises(ValueError):
                with viwid.RecordingReader(path) as r:
                    for env in r:
                        got.append(env)
            self.assertEqual(len(got), 1)  # everything before the damage
            for version in (0, 2):  # only the version this reader knows
                h = recording_pb2.RecordingHeader(magic="viwid-recording", format_version=version)
                data = h.SerializeToString()
                with open(path, "wb") as f:
                    f.write(_varint(len(data)) + data)
                with self.assertRaises(ValueError):
                    viwid.RecordingReader(path)
        finally:
            shutil.rmtree(d)

    def test_receive_timeout_holds_while_junk_keeps_coming(self):
        # The junk comes from another process (a thread here would share the
        # GIL and leave gaps): 20 one-frame messages every 2 ms for <= 10 s.
        d = tempfile.mkdtemp(prefix="viwid-pytest-")
        endpoint = "ipc://%s/junk.sock" % d
        junk = subprocess.Popen([sys.executable, "-c", (
            "import sys, time, zmq\n"
            "s = zmq.Context().socket(zmq.PUB)\n"
            "s.setsockopt(zmq.LINGER, 0)\n"
            "s.bind(sys.argv[1])\n"
            "end = time.time() + 10\n"
            "while time.time() < end:\n"
            "    for _ in range(20):\n"
            "        s.send(b'pose')\n"
            "    time.sleep(0.002)\n"), endpoint])
        sub = viwid.Subscriber(endpoint, topics=["pose"])
        try:
            for _ in range(100):
                if sub.malformed:
                    break
                self.assertIsNone(sub.receive(200))
            self.assertGreater(sub.malformed, 0)
            self.assertIsNone(sub.receive(200))
            self.assertIsNone(junk.poll(), "receive(200) waited until the publisher stopped")
        finally:
            junk.kill()
            junk.wait()
            sub.close()
            shutil.rmtree(d)

if __name__ == "__main__":
    VIWIDD = sys.argv.pop(1)
    unittest.main(verbosity=2)
