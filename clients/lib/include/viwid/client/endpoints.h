// Where the daemon listens, and how a client authenticates to it.
//
// The defaults follow the rule shared with viwidd (viwid::io::ResolveEndpoints,
// documented in proto/viwid/v1/config.proto): ipc:// sockets under the
// daemon's runtime directory. A client given the daemon's configuration file
// resolves the same endpoints the daemon binds, so both sides agree without
// configuring the endpoints twice.
#pragma once

#include <optional>
#include <string>

namespace viwid::client {

// The three sockets of a daemon (DESIGN §2).
struct Endpoints {
  std::string input;    // the daemon's PULL socket: sensor envelopes in
  std::string publish;  // the daemon's PUB socket: topics out
  std::string control;  // the daemon's REP socket: requests
};

// CurveZMQ client keys: needed for every tcp:// endpoint of a daemon that has
// keys configured (its remote endpoints require them). Keys are Z85 text, 40
// characters each, as zmq_curve_keypair and `viwid keygen` write;
// LoadCurveClientKeys (curve_keys.h) reads them from key files.
struct CurveClientKeys {
  std::string server_public;  // the daemon's public key
  std::string client_public;  // this client's key pair
  std::string client_secret;
};

// Options shared by every client socket.
struct SocketOptions {
  std::optional<CurveClientKeys> curve;  // unset: plain (local endpoints)
  int linger_ms = 1000;                  // how long close() may wait for unsent data
};

// The endpoints a daemon started with no configuration file binds.
Endpoints DefaultEndpoints();

// The endpoints of a daemon started with `--runtime_dir dir` (and no
// endpoints configured): ipc://<dir>/{input,publish,control}.sock.
Endpoints EndpointsInRuntimeDir(const std::string& dir);

// The endpoints a daemon started with `--config path` binds. Throws
// std::runtime_error naming the file when it cannot be read or parsed.
Endpoints EndpointsFromConfigFile(const std::string& path);

}  // namespace viwid::client
