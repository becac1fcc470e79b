// Socket setup shared by the client classes (private to viwid_client).
#pragma once

#include <string>
#include <zmq.hpp>

#include "viwid/client/endpoints.h"

namespace viwid::client::detail {

// Applies linger and, when keys are given, CurveZMQ client keys. Throws
// std::runtime_error for keys that are not 40 characters of Z85.
void ConfigureSocket(zmq::socket_t& socket, const SocketOptions& options);

// Connects, turning ZeroMQ's error into a message that names the endpoint.
void Connect(zmq::socket_t& socket, const std::string& endpoint);

}  // namespace viwid::client::detail
