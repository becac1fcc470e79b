#include "socket_util.h"

#include <stdexcept>

#include "viwid/io/curve_keys.h"

namespace viwid::client::detail {
namespace {

void CheckKey(const std::string& key, const char* what) {
  // Z85 encodes the 32-byte key as 40 printable characters.
  if (!io::IsZ85Key(key)) {
    throw std::runtime_error(std::string("CurveZMQ ") + what +
                             " must be 40 characters of Z85 (as viwid keygen writes), got " +
                             std::to_string(key.size()) + " characters");
  }
}

}  // namespace

void ConfigureSocket(zmq::socket_t& socket, const SocketOptions& options) {
  socket.set(zmq::sockopt::linger, options.linger_ms);
  if (options.curve) {
    if (!zmq_has("curve")) {
      throw std::runtime_error("CurveZMQ keys given but this libzmq has no CURVE support");
    }
    const CurveClientKeys& k = *options.curve;
    CheckKey(k.server_public, "server public key");
    CheckKey(k.client_public, "client public key");
    CheckKey(k.client_secret, "client secret key");
    socket.set(zmq::sockopt::curve_serverkey, k.server_public);
    socket.set(zmq::sockopt::curve_publickey, k.client_public);
    socket.set(zmq::sockopt::curve_secretkey, k.client_secret);
  }
}

void Connect(zmq::socket_t& socket, const std::string& endpoint) {
  try {
    socket.connect(endpoint);
  } catch (const zmq::error_t& e) {
    throw std::runtime_error("cannot connect to '" + endpoint + "': " + e.what());
  }
}

}  // namespace viwid::client::detail
