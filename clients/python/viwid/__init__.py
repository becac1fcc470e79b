"""Python client of viwid, the WiFi-bearing + odometry SLAM daemon.

Talks to viwidd over ZeroMQ (Debian's python3-zmq) with the viwid.v1 protobuf
messages (python3-protobuf). The generated message classes live in the
subpackage ``viwid.v1`` (built from proto/ by CMake into <build>/python, and
installed beside this package):

    from viwid import Publisher, Subscriber, ControlClient, default_endpoints
    from viwid.v1 import sensors_pb2

Everything that takes an endpoint defaults to the daemon's default endpoints
(the same rule as viwidd: ipc:// sockets under its runtime directory).
"""

from viwid.endpoints import (  # noqa: F401
    Endpoints,
    default_endpoints,
    endpoints_from_config,
    endpoints_in_runtime_dir,
)
from viwid.client import (  # noqa: F401
    ControlClient,
    ControlError,
    CurveKeys,
    Publisher,
    Subscriber,
    TOPICS,
)
from viwid.keys import KeyFileError, load_curve_keys, read_key_file  # noqa: F401
from viwid.recording import RecordingReader, RecordingWriter  # noqa: F401
from viwid.poses import make_odometry, pose_to_tuple  # noqa: F401

__all__ = [
    "ControlClient",
    "ControlError",
    "CurveKeys",
    "Endpoints",
    "KeyFileError",
    "Publisher",
    "RecordingReader",
    "RecordingWriter",
    "Subscriber",
    "TOPICS",
    "default_endpoints",
    "endpoints_from_config",
    "endpoints_in_runtime_dir",
    "load_curve_keys",
    "make_odometry",
    "pose_to_tuple",
    "read_key_file",
]
