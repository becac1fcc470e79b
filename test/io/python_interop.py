#!/usr/bin/python3
"""Cross-language recording test: Python (plain protobuf + zlib, no viwid code)
writes a recording that the C++ reader must accept, and reads one that the C++
writer produced. Usage: python_interop.py <viwid_io_test> <python proto dir>."""
import os
import subprocess
import sys
import tempfile
import zlib

sys.path.insert(0, sys.argv[2])
from viwid.v1 import envelope_pb2, recording_pb2  # noqa: E402


def varint(n):
    out = bytearray()
    while True:
        b = n & 0x7F
        n >>= 7
        if n:
            out.append(b | 0x80)
        else:
            out.append(b)
            return bytes(out)


def frames(data):
    """Yields the payload of each delimited message."""
    pos = 0
    while pos < len(data):
        n, shift = 0, 0
        while True:
            b = data[pos]
            pos += 1
            n |= (b & 0x7F) << shift
            shift += 7
            if not b & 0x80:
                break
        yield data[pos:pos + n]
        pos += n
    assert pos == len(data), "trailing bytes"


def write_recording(path):
    header = recording_pb2.RecordingHeader(
        magic="viwid-recording", format_version=1, producer="python_interop.py")
    envelopes = [envelope_pb2.Envelope(), envelope_pb2.Envelope()]
    envelopes[0].bearing.ap_mac = "py:01"
    envelopes[0].bearing.azimuth_rad = 0.5
    envelopes[1].odometry.timestamp_ns = 1700000000000000123
    with open(path, "wb") as f:
        h = header.SerializeToString()
        f.write(varint(len(h)) + h)
        for e in envelopes:
            b = e.SerializeToString()
            r = recording_pb2.Record(envelope=b, crc32=zlib.crc32(b)).SerializeToString()
            f.write(varint(len(r)) + r)


def check_recording(path):
    with open(path, "rb") as f:
        data = f.read()
    it = frames(data)
    header = recording_pb2.RecordingHeader.FromString(next(it))
    assert header.magic == "viwid-recording" and header.format_version == 1, header
    assert header.producer == "interop_test.cc", header
    envelopes = []
    for payload in it:
        record = recording_pb2.Record.FromString(payload)
        assert zlib.crc32(record.envelope) == record.crc32, "crc mismatch"
        envelopes.append(envelope_pb2.Envelope.FromString(record.envelope))
    assert len(envelopes) == 2, envelopes
    assert envelopes[0].pose.timestamp_ns == 42 and envelopes[0].pose.num_aps == 3
    assert envelopes[1].ap_map.aps[0].ap_mac == "cc:02"


def main():
    with tempfile.TemporaryDirectory() as tmp:
        py_rec = os.path.join(tmp, "from_python.viwidrec")
        cc_rec = os.path.join(tmp, "from_cpp.viwidrec")
        write_recording(py_rec)
        env = dict(os.environ, VIWID_INTEROP_IN=py_rec, VIWID_INTEROP_OUT=cc_rec)
        run = subprocess.run([sys.argv[1], "--gtest_filter=InteropTest.*"], env=env,
                             capture_output=True, text=True)
        if run.returncode != 0 or "[  PASSED  ] 1 test" not in run.stdout:
            print(run.stdout, run.stderr)
            sys.exit("C++ side failed")
        check_recording(cc_rec)
    print("python <-> C++ recordings agree")


if __name__ == "__main__":
    main()
