"""CurveZMQ key files: the format `viwid keygen` writes and viwidd reads
(proto/include/viwid/io/curve_keys.h has the C++ side).

A key is Z85 text, 40 characters encoding 32 bytes, as zmq_curve_keypair
makes it. A key file holds exactly one key on a line of its own; blank lines
and lines starting with '#' are ignored. NAME.key is a public key, NAME.secret
the secret key, which must be readable by its owner only (mode 0600 or 0400).

    keys = viwid.load_curve_keys("server.key", "/home/me/.config/viwid/base")
    sub = viwid.Subscriber("tcp://robot:7002", curve=keys)
"""

import os
import stat

import zmq

from viwid.client import CurveKeys

Z85_ALPHABET = ("0123456789abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                ".-:+=^!/*?&<>()[]{}@%$#")
_Z85_VALUE = {c: i for i, c in enumerate(Z85_ALPHABET)}
_MAX_KEY_FILE_BYTES = 4096


class KeyFileError(ValueError):
    """A key file that cannot be used; the message names the file."""


def is_z85_key(text):
    """True for 40 Z85 characters whose every 5-character group fits 32 bits."""
    if len(text) != 40 or any(c not in _Z85_VALUE for c in text):
        return False
    for g in range(0, 40, 5):
        value = 0
        for c in text[g:g + 5]:
            value = value * 85 + _Z85_VALUE[c]
        if value > 0xFFFFFFFF:
            return False
    return True


def read_key_file(path, secret=False):
    """The key in a key file, as str; raises KeyFileError."""
    what = "CurveZMQ %s key file '%s'" % ("secret" if secret else "public", path)
    try:
        # O_NONBLOCK: a FIFO (or device) must be refused below, not block the
        # open waiting for a writer; the C++ reader opens the same way.
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | os.O_CLOEXEC)
        with os.fdopen(fd, "rb") as f:
            st = os.fstat(f.fileno())
            if not stat.S_ISREG(st.st_mode):
                raise KeyFileError(what + ": not a regular file")
            mode = stat.S_IMODE(st.st_mode)
            if secret and mode & 0o077:
                raise KeyFileError("%s is accessible by group or other (mode %04o); it must be "
                                   "readable by its owner only: chmod 600 '%s'" % (what, mode, path))
            if not secret and mode & 0o022:
                raise KeyFileError("%s is writable by group or other (mode %04o)" % (what, mode))
            data = f.read(_MAX_KEY_FILE_BYTES + 1)
    except OSError as e:
        raise KeyFileError("%s: %s" % (what, e.strerror))
    if len(data) > _MAX_KEY_FILE_BYTES:
        raise KeyFileError("%s: larger than %d bytes" % (what, _MAX_KEY_FILE_BYTES))
    # Exactly the C++ reader's trim (proto/src/curve_keys.cc): str.strip()
    # would also drop \v, \f and \x1c-\x1f, accepting files viwidd refuses.
    lines = [l.strip(" \t\r") for l in data.decode("ascii", "replace").split("\n")]
    keys = [l for l in lines if l and not l.startswith("#")]
    if len(keys) != 1:
        raise KeyFileError(what + (" holds no key" if not keys else " holds more than one key line"))
    if not is_z85_key(keys[0]):
        raise KeyFileError(what + " is not a CurveZMQ key (expected 40 characters of Z85)")
    return keys[0]


def load_curve_keys(server_key_file, client_key):
    """CurveKeys for the sockets' curve= argument, from files.

    server_key_file: the daemon's public key (its NAME.key). client_key: this
    client's key pair as PREFIX, PREFIX.secret or PREFIX.key; PREFIX.secret is
    read and the public key derived from it, and a PREFIX.key beside it must
    hold that same key. The same rules as the C++ LoadCurveClientKeys.
    """
    prefix = client_key
    for suffix in (".secret", ".key"):
        if prefix.endswith(suffix) and len(prefix) > len(suffix):
            prefix = prefix[:-len(suffix)]
            break
    server_public = read_key_file(server_key_file)
    client_secret = read_key_file(prefix + ".secret", secret=True)
    client_public = zmq.curve_public(client_secret.encode("ascii")).decode("ascii")
    if os.path.exists(prefix + ".key") and read_key_file(prefix + ".key") != client_public:
        raise KeyFileError("'%s.key' does not hold the public key of '%s.secret'" % (prefix, prefix))
    return CurveKeys(server_public, client_public, client_secret)
