"""Recordings (recording.proto) from Python: a RecordingHeader, then Records,
each a varint length and that many bytes; a Record holds one serialized
Envelope and its zlib CRC-32."""

import time
import zlib

from viwid.v1 import envelope_pb2, recording_pb2

MAGIC = "viwid-recording"
FORMAT_VERSION = 1


def _varint(n):
    out = bytearray()
    while True:
        b = n & 0x7F
        n >>= 7
        if n:
            out.append(b | 0x80)
        else:
            out.append(b)
            return bytes(out)


def _parse(message, data, what):
    """ParseFromString, with protobuf's DecodeError reported as ValueError
    (the one exception this module raises for damage)."""
    try:
        message.ParseFromString(data)
    except Exception as e:  # google.protobuf.message.DecodeError is no ValueError
        raise ValueError("%s does not parse: %s" % (what, e)) from e


class RecordingWriter:
    def __init__(self, path, producer="viwid python", description=""):
        self._f = open(path, "wb")
        header = recording_pb2.RecordingHeader(
            magic=MAGIC, format_version=FORMAT_VERSION, producer=producer,
            created_unix_ns=time.time_ns(), description=description)
        self._frame(header.SerializeToString())
        self.records = 0

    def _frame(self, data):
        self._f.write(_varint(len(data)))
        self._f.write(data)

    def append(self, envelope):
        data = envelope.SerializeToString()
        rec = recording_pb2.Record(envelope=data, crc32=zlib.crc32(data) & 0xFFFFFFFF)
        self._frame(rec.SerializeToString())
        self.records += 1

    def close(self):
        self._f.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


class RecordingReader:
    """Iterates over the envelopes; raises ValueError at damage (with the byte offset)."""

    def __init__(self, path, max_record_bytes=64 << 20):
        self._f = open(path, "rb")
        self._max = max_record_bytes
        self.header = recording_pb2.RecordingHeader()
        try:
            data = self._next_frame()
            if data is None:
                raise ValueError("%s: empty file" % path)
            _parse(self.header, data, "%s: the header" % path)
            if self.header.magic != MAGIC:
                raise ValueError("%s: not a viwid recording" % path)
            # As the C++ reader: exactly the version this reader knows.
            if self.header.format_version != FORMAT_VERSION:
                raise ValueError("%s: recording format version %d is not supported (this reader"
                                 " reads version %d)"
                                 % (path, self.header.format_version, FORMAT_VERSION))
        except BaseException:
            self._f.close()
            raise

    def _next_frame(self):
        start = self._f.tell()
        n, shift = 0, 0
        while True:
            b = self._f.read(1)
            if not b:
                if shift == 0:
                    return None
                raise ValueError("truncated length at byte %d" % start)
            n |= (b[0] & 0x7F) << shift
            shift += 7
            if not b[0] & 0x80:
                break
            if shift > 63:
                raise ValueError("malformed length at byte %d" % start)
        if n > self._max:
            raise ValueError("record of %d bytes at byte %d is too large" % (n, start))
        data = self._f.read(n)
        if len(data) != n:
            raise ValueError("truncated record at byte %d" % start)
        return data

    def __iter__(self):
        while True:
            start = self._f.tell()
            data = self._next_frame()
            if data is None:
                return
            rec = recording_pb2.Record()
            _parse(rec, data, "the record at byte %d" % start)
            if zlib.crc32(rec.envelope) & 0xFFFFFFFF != rec.crc32:
                raise ValueError("checksum mismatch in the record at byte %d" % start)
            env = envelope_pb2.Envelope()
            _parse(env, rec.envelope, "the envelope in the record at byte %d" % start)
            yield env

    def close(self):
        self._f.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
