"""Where the daemon listens: the rule shared with viwidd (config.proto).

An empty endpoint means ipc://<runtime_dir>/<name>.sock with name input,
publish or control, where <runtime_dir> is EndpointConfig.runtime_dir if set,
else $RUNTIME_DIRECTORY (its first entry; set by systemd), else
$XDG_RUNTIME_DIR/viwid, else /tmp/viwid-<uid>.
"""

import collections
import os

Endpoints = collections.namedtuple("Endpoints", ["input", "publish", "control"])


def resolve_runtime_dir(runtime_dir="", environ=None):
    """The runtime directory by the shared rule (empty variables are unset)."""
    env = os.environ if environ is None else environ
    if runtime_dir:
        return runtime_dir
    systemd = env.get("RUNTIME_DIRECTORY", "")
    if systemd:
        # systemd passes several directories separated by ':'; the first is ours.
        return systemd.split(":")[0]
    xdg = env.get("XDG_RUNTIME_DIR", "")
    if xdg:
        return os.path.join(xdg, "viwid")
    return "/tmp/viwid-%d" % os.getuid()


def _resolve(cfg, environ=None):
    run = resolve_runtime_dir(cfg.runtime_dir, environ)

    def one(value, name):
        return value if value else "ipc://%s/%s.sock" % (run, name)

    return Endpoints(one(cfg.input, "input"), one(cfg.publish, "publish"),
                     one(cfg.control, "control"))


def default_endpoints(environ=None):
    """The endpoints of a daemon started without a configuration file."""
    from viwid.v1 import config_pb2
    return _resolve(config_pb2.EndpointConfig(), environ)


def endpoints_in_runtime_dir(runtime_dir):
    """The endpoints of a daemon started with --runtime_dir DIR."""
    from viwid.v1 import config_pb2
    return _resolve(config_pb2.EndpointConfig(runtime_dir=runtime_dir))


def endpoints_from_config(path, environ=None):
    """The endpoints a daemon started with --config PATH binds."""
    from google.protobuf import text_format
    from viwid.v1 import config_pb2
    with open(path) as f:
        cfg = text_format.Parse(f.read(), config_pb2.DaemonConfig())
    return _resolve(cfg.endpoints, environ)
