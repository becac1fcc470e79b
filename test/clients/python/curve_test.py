#!/usr/bin/python3
"""The Python client with CurveZMQ keys against a real viwidd: keys written by
the real `viwid keygen`, every endpoint on TCP behind CURVE; an allowed client
publishes, subscribes and controls; an unknown key gets no control reply and
receives nothing. Run by ctest:
    curve_test.py <path to viwidd> <path to viwid>   (PYTHONPATH = <build>/python)
"""
import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
import unittest

import viwid
from viwidd_process import Viwidd

VIWIDD = VIWID = None  # set from argv
T0 = 1700000000 * 10**9


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class CurveTest(unittest.TestCase):
    def keygen(self, out, name):
        subprocess.run([VIWID, "keygen", "--output", out, "--name", name], check=True,
                       stdout=subprocess.DEVNULL)
        return os.path.join(out, name)

    def setUp(self):
        self.dir = tempfile.mkdtemp(prefix="viwid-pycurve-")
        keys = os.path.join(self.dir, "keys")
        clients = os.path.join(keys, "clients")
        self.server = self.keygen(keys, "server")
        self.base = self.keygen(os.path.join(self.dir, "base"), "base")
        self.intruder = self.keygen(os.path.join(self.dir, "intruder"), "intruder")
        os.mkdir(clients, 0o755)
        shutil.copy(self.base + ".key", clients)
        self.eps = viwid.Endpoints(*["tcp://127.0.0.1:%d" % free_port() for _ in range(3)])
        config = os.path.join(self.dir, "viwidd.textproto")
        with open(config, "w") as f:
            f.write('endpoints { input: "%s" publish: "%s" control: "%s" '
                    'curve_secret_key_file: "%s.secret" curve_allowed_clients_dir: "%s" }\n'
                    'publish { status_interval_s: 0.2 }\n'
                    % (self.eps.input, self.eps.publish, self.eps.control, self.server, clients))
        self.daemon = Viwidd(VIWIDD, self.dir, [
            "--config=" + config, "--runtime_dir=" + os.path.join(self.dir, "run"),
            "--state_dir=" + os.path.join(self.dir, "state")])
        self.allowed = viwid.load_curve_keys(self.server + ".key", self.base)
        with viwid.ControlClient(self.eps.control, timeout_ms=300, attempts=1,
                                 curve=self.allowed) as probe:
            self.daemon.wait_ready(probe.status)

    def tearDown(self):
        self.daemon.stop()
        shutil.rmtree(self.dir, ignore_errors=True)

    def test_keys_load_like_the_cpp_client(self):
        self.assertEqual(self.allowed, viwid.load_curve_keys(self.server + ".key",
                                                             self.base + ".secret"))
        self.assertEqual(self.allowed.client_public, viwid.read_key_file(self.base + ".key"))
        os.chmod(self.base + ".secret", 0o640)
        with self.assertRaisesRegex(viwid.KeyFileError, "group or other"):
            viwid.load_curve_keys(self.server + ".key", self.base)

    def test_allowed_key_publishes_subscribes_and_controls(self):
        with viwid.Subscriber(self.eps.publish, topics=["pose", "status"],
                              curve=self.allowed) as sub:
            self.assertIsNotNone(sub.receive(5000), "no status from the daemon")
            with viwid.Publisher(self.eps.input, curve=self.allowed) as pub:
                for i in range(10):
                    pub.send_odometry(viwid.make_odometry(T0 + i * 50 * 10**6, 0.1 * i, 0.0))
                poses = 0
                deadline = time.time() + 10
                while poses < 10 and time.time() < deadline:
                    m = sub.receive(200)
                    if m and m[0] == "pose":
                        poses += 1
            self.assertEqual(poses, 10)
        with viwid.ControlClient(self.eps.control, curve=self.allowed) as c:
            self.assertEqual(c.status().received["odometry"], 10)

    def test_unknown_key_gets_no_reply_and_receives_nothing(self):
        intruder = viwid.load_curve_keys(self.server + ".key", self.intruder)
        with viwid.ControlClient(self.eps.control, timeout_ms=500, attempts=1,
                                 curve=intruder) as c:
            with self.assertRaises(viwid.ControlError):
                c.status()
        with viwid.Subscriber(self.eps.publish, curve=intruder) as sub:
            self.assertIsNone(sub.receive(1000))  # status goes out every 0.2 s
        with viwid.ControlClient(self.eps.control, curve=self.allowed) as c:
            self.assertGreaterEqual(c.status().rejected["auth/unknown_key"], 2)


class KeyFileTest(unittest.TestCase):
    """The key file reader alone (no daemon): what it refuses, and how."""

    def setUp(self):
        self.dir = tempfile.mkdtemp(prefix="viwid-pykeys-")

    def tearDown(self):
        shutil.rmtree(self.dir, ignore_errors=True)

    def test_a_fifo_is_refused_not_waited_on(self):
        fifo = os.path.join(self.dir, "server.key")
        os.mkfifo(fifo, 0o644)
        # A blocking open() would wait for a writer forever: SIGALRM turns
        # that into a failure instead of a hung test.
        def blocked(*_):
            raise AssertionError("read_key_file blocked on a FIFO")
        signal.signal(signal.SIGALRM, blocked)
        signal.alarm(5)
        try:
            with self.assertRaisesRegex(viwid.KeyFileError, "not a regular file"):
                viwid.read_key_file(fifo)
        finally:
            signal.alarm(0)

    def test_only_what_the_cpp_reader_trims_is_trimmed(self):
        key = "Yne@$w-vo<fVvi]a<NY6T1ed:M$fCG*[IaLV{hID"
        path = os.path.join(self.dir, "a.key")
        for text, ok in (("  %s \t\r\n" % key, True), ("%s\v\n" % key, False),
                         ("\f%s\n" % key, False), ("%s\x1c\n" % key, False)):
            with open(path, "w") as f:
                f.write(text)
            os.chmod(path, 0o644)
            if ok:
                self.assertEqual(viwid.read_key_file(path), key)
            else:
                with self.assertRaisesRegex(viwid.KeyFileError, "not a CurveZMQ key"):
                    viwid.read_key_file(path)


if __name__ == "__main__":
    VIWIDD, VIWID = sys.argv[1], sys.argv[2]
    unittest.main(argv=sys.argv[:1])
