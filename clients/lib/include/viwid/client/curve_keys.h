// CurveZMQ keys on the client side: generate a key pair (what `viwid keygen`
// writes) and load the keys a client needs from key files. The file format
// (Z85 text, '#' comments) is viwid::io's (proto/include/viwid/io/curve_keys.h,
// docs/daemon.md "Security").
#pragma once

#include <string>

#include "viwid/client/endpoints.h"

namespace viwid::client {

struct CurveKeyPair {
  std::string public_key;  // Z85, 40 characters
  std::string secret_key;  // Z85, 40 characters
};

// A fresh key pair (zmq_curve_keypair). Throws std::runtime_error when this
// libzmq has no CURVE support.
CurveKeyPair GenerateCurveKeyPair();

// The public key belonging to a secret key (zmq_curve_public). Throws
// std::runtime_error for a key that is not Z85 or without CURVE support.
std::string CurvePublicKey(const std::string& secret_key);

// The keys for SocketOptions::curve, from files: `server_key_file` is the
// daemon's public key (its NAME.key); `client_key` names this client's key
// pair as PREFIX, PREFIX.secret or PREFIX.key. PREFIX.secret is read (it must
// be private: mode 0600 or 0400) and the public key derived from it; a
// PREFIX.key beside it must hold that same key. Throws std::runtime_error
// naming the file and the problem.
CurveClientKeys LoadCurveClientKeys(const std::string& server_key_file,
                                    const std::string& client_key);

}  // namespace viwid::client
