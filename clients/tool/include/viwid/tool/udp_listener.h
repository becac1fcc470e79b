// A bound UDP socket that the live nexmon bridge reads datagrams from.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace viwid::tool {

class UdpListener {
 public:
  // Binds "HOST:PORT" (IPv4 address or host name; port 0 = any free port).
  // Throws std::runtime_error naming the address on failure.
  explicit UdpListener(const std::string& host_port);
  ~UdpListener();
  UdpListener(const UdpListener&) = delete;
  UdpListener& operator=(const UdpListener&) = delete;

  // Waits up to timeout_ms for a datagram; false on timeout or a signal.
  // *data holds the datagram (UDP payload), *t_ns the wall-clock time of
  // its arrival (CLOCK_REALTIME, ns). Throws std::runtime_error on a socket
  // error.
  bool Receive(int timeout_ms, std::vector<uint8_t>* data, int64_t* t_ns);

  std::string bound_address() const { return bound_; }  // "127.0.0.1:40123"

 private:
  int fd_ = -1;
  std::string bound_;
};

// Splits "HOST:PORT"; false if there is no ':' or the port is not 0..65535.
bool SplitHostPort(const std::string& host_port, std::string* host, uint16_t* port);

}  // namespace viwid::tool
