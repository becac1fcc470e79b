"""Sockets to a viwid daemon: publish sensor data, subscribe to its outputs,
control requests. The same operations and semantics as the C++ client
library (clients/lib, viwid::client):

- Publisher: PUSH to the daemon's PULL input, one viwid.v1.Envelope per
  message. The daemon drops (and counts) input when its queue is full.
- Subscriber: SUB to the daemon's PUB; every message is two frames
  [topic, payload], the payload a serialized message of the topic's type
  (TOPICS). A late subscriber misses what was published before its
  subscription reached the daemon; wait for the first message (the daemon
  publishes "status" every second) before relying on the stream.
- ControlClient: REQ to the daemon's REP, viwid.v1.Request / Reply, with a
  timeout per attempt; on timeout the socket is closed and a new one
  connected before retrying (ZeroMQ's "lazy pirate"), since a REQ socket
  whose reply never came cannot send again.
"""

import collections
import itertools
import random
import time

import zmq

from viwid.endpoints import default_endpoints
from viwid.v1 import control_pb2, envelope_pb2, estimates_pb2, sensors_pb2, status_pb2

# Topic -> message class of its payload.
TOPICS = {
    "pose": estimates_pb2.PoseEstimate,
    "map_to_odom": estimates_pb2.MapToOdom,
    "ap_map": estimates_pb2.ApMap,
    "status": status_pb2.Status,
    "bearing": sensors_pb2.Bearing,
}

# CurveZMQ keys for the tcp:// endpoints of a daemon that has keys configured
# (Z85 text, 40 characters each, as `viwid keygen` and zmq.curve_keypair()
# write them); viwid.load_curve_keys() reads them from key files.
CurveKeys = collections.namedtuple("CurveKeys",
                                   ["server_public", "client_public", "client_secret"])


class ControlError(RuntimeError):
    """No reply in time, an unparsable reply, or a refused request."""


def _configure(sock, curve, linger_ms):
    sock.setsockopt(zmq.LINGER, linger_ms)
    if curve is not None:
        for name, key in zip(CurveKeys._fields, curve):
            if len(key) != 40:
                raise ValueError("CurveZMQ %s must be 40 characters of Z85" % name)
        sock.setsockopt(zmq.CURVE_SERVERKEY, _b(curve.server_public))
        sock.setsockopt(zmq.CURVE_PUBLICKEY, _b(curve.client_public))
        sock.setsockopt(zmq.CURVE_SECRETKEY, _b(curve.client_secret))


def _b(s):
    return s.encode("ascii") if isinstance(s, str) else s


class Publisher:
    """Sends odometry, CSI and bearings to the daemon's input."""

    def __init__(self, endpoint=None, context=None, send_hwm=10000, curve=None, linger_ms=1000):
        self._ctx = context or zmq.Context.instance()
        self._sock = self._ctx.socket(zmq.PUSH)
        _configure(self._sock, curve, linger_ms)
        self._sock.setsockopt(zmq.SNDHWM, send_hwm)
        self._sock.connect(endpoint or default_endpoints().input)
        self.sent = 0

    def send(self, envelope, timeout_ms=-1):
        """Queues one viwid.v1.Envelope; False if it could not be queued in time."""
        return self.send_bytes(envelope.SerializeToString(), timeout_ms)

    def send_odometry(self, odometry, timeout_ms=-1):
        e = envelope_pb2.Envelope()
        e.odometry.CopyFrom(odometry)
        return self.send(e, timeout_ms)

    def send_csi(self, packet, timeout_ms=-1):
        e = envelope_pb2.Envelope()
        e.csi.CopyFrom(packet)
        return self.send(e, timeout_ms)

    def send_bearing(self, bearing, timeout_ms=-1):
        e = envelope_pb2.Envelope()
        e.bearing.CopyFrom(bearing)
        return self.send(e, timeout_ms)

    def send_bytes(self, data, timeout_ms=-1):
        self._sock.setsockopt(zmq.SNDTIMEO, timeout_ms)
        try:
            self._sock.send(data)
        except zmq.Again:
            return False
        self.sent += 1
        return True

    def close(self):
        self._sock.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


class Subscriber:
    """Receives what the daemon publishes, parsed by topic."""

    def __init__(self, endpoint=None, topics=None, context=None, receive_hwm=100000,
                 curve=None, linger_ms=0):
        self._ctx = context or zmq.Context.instance()
        self._sock = self._ctx.socket(zmq.SUB)
        _configure(self._sock, curve, linger_ms)
        self._sock.setsockopt(zmq.RCVHWM, receive_hwm)
        self._topics = set(topics) if topics is not None else set(TOPICS)
        for t in self._topics:
            self._sock.setsockopt(zmq.SUBSCRIBE, t.encode())
        self._sock.connect(endpoint or default_endpoints().publish)
        self.received = 0
        self.malformed = 0

    def receive(self, timeout_ms=-1):
        """(topic, message) of the next message, or None after timeout_ms.

        Subscriptions match by prefix, so topics are compared exactly here;
        malformed messages are skipped and counted. An unknown topic (from a
        newer daemon) comes back with its payload as bytes.
        """
        poller = zmq.Poller()
        poller.register(self._sock, zmq.POLLIN)
        # One deadline for the whole call: skipped messages must not restart
        # the wait, or a steady stream of them would keep it from returning.
        deadline = None if timeout_ms < 0 else time.monotonic() + timeout_ms / 1000.0
        first = True
        while True:
            wait = None
            if deadline is not None:
                wait = max(0, int((deadline - time.monotonic()) * 1000))
                if wait == 0 and not first:
                    return None
            first = False
            if not poller.poll(wait):
                return None
            frames = self._sock.recv_multipart(zmq.NOBLOCK)
            if len(frames) != 2:
                self.malformed += 1
                continue
            topic = frames[0].decode("ascii", "replace")
            if topic not in self._topics:
                continue
            cls = TOPICS.get(topic)
            if cls is None:
                self.received += 1
                return topic, frames[1]
            msg = cls()
            try:
                msg.ParseFromString(frames[1])
            except Exception:  # protobuf raises DecodeError; any failure is malformed
                self.malformed += 1
                continue
            self.received += 1
            return topic, msg

    def __iter__(self):
        """Yields (topic, message) forever."""
        while True:
            m = self.receive()
            if m is not None:
                yield m

    def close(self):
        self._sock.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


class ControlClient:
    """Control requests with timeouts (status, get_map, save_map, load_map, reset)."""

    def __init__(self, endpoint=None, context=None, timeout_ms=2000, attempts=3, curve=None):
        self._ctx = context or zmq.Context.instance()
        self.endpoint = endpoint or default_endpoints().control
        self._timeout_ms = timeout_ms
        self._attempts = max(1, attempts)
        self._curve = curve
        self._ids = itertools.count(random.getrandbits(31) | 1)
        self._sock = None

    def _connect(self):
        self._sock = self._ctx.socket(zmq.REQ)
        _configure(self._sock, self._curve, 0)  # an abandoned request must not linger
        self._sock.setsockopt(zmq.SNDTIMEO, self._timeout_ms)
        self._sock.connect(self.endpoint)

    def _drop(self):
        if self._sock is not None:
            self._sock.close()
            self._sock = None

    def call(self, request):
        """Sends a viwid.v1.Request (request_id assigned here); returns the Reply.

        Raises ControlError when no reply comes after every attempt. A reply
        with ok = False is returned as it is.
        """
        request.request_id = next(self._ids)
        data = request.SerializeToString()
        for _ in range(self._attempts):
            if self._sock is None:
                self._connect()
            try:
                self._sock.send(data)
            except zmq.Again:
                self._drop()
                continue
            poller = zmq.Poller()
            poller.register(self._sock, zmq.POLLIN)
            if poller.poll(self._timeout_ms):
                reply = control_pb2.Reply()
                try:
                    reply.ParseFromString(self._sock.recv(zmq.NOBLOCK))
                except Exception as e:
                    self._drop()
                    raise ControlError("control reply from %s is not a viwid.v1.Reply: %s"
                                       % (self.endpoint, e))
                if reply.request_id == request.request_id:
                    return reply
            # Lazy pirate: this REQ socket is stuck; start over with a new one.
            self._drop()
        raise ControlError("no reply from daemon at %s after %d attempt(s) of %d ms"
                           % (self.endpoint, self._attempts, self._timeout_ms))

    def _ok(self, request):
        reply = self.call(request)
        if not reply.ok:
            raise ControlError("daemon refused: %s" % (reply.error or "(no reason given)"))
        return reply

    def status(self):
        q = control_pb2.Request()
        q.status.SetInParent()
        return self._ok(q).status

    def get_map(self):
        q = control_pb2.Request()
        q.get_map.SetInParent()
        return self._ok(q).map

    def save_map(self, path=""):
        q = control_pb2.Request()
        q.save_map.path = path
        return self._ok(q).path

    def load_map(self, path=""):
        q = control_pb2.Request()
        q.load_map.path = path
        return self._ok(q).path

    def reset(self, keep_map=True):
        q = control_pb2.Request()
        q.reset.keep_map = keep_map
        self._ok(q)

    def close(self):
        self._drop()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
