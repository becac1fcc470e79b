#include "viwid/client/endpoints.h"

#include <stdexcept>

#include "viwid/io/config.h"
#include "viwid/io/paths.h"

namespace viwid::client {
namespace {

Endpoints FromResolved(const io::ResolvedEndpoints& r) { return {r.input, r.publish, r.control}; }

}  // namespace

Endpoints DefaultEndpoints() { return FromResolved(io::ResolveEndpoints(v1::EndpointConfig())); }

Endpoints EndpointsInRuntimeDir(const std::string& dir) {
  v1::EndpointConfig c;
  c.set_runtime_dir(dir);
  return FromResolved(io::ResolveEndpoints(c));
}

Endpoints EndpointsFromConfigFile(const std::string& path) {
  v1::DaemonConfig config;
  std::string error;
  if (!io::LoadDaemonConfig(path, &config, &error)) throw std::runtime_error(error);
  return FromResolved(io::ResolveEndpoints(config.endpoints()));
}

}  // namespace viwid::client
