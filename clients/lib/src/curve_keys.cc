#include "viwid/client/curve_keys.h"

#include <sys/stat.h>
#include <zmq.h>

#include <stdexcept>

#include "viwid/io/curve_keys.h"

namespace viwid::client {
namespace {

void RequireCurve() {
  if (!zmq_has("curve")) {
    throw std::runtime_error("this libzmq was built without CURVE support (zmq_has(\"curve\"))");
  }
}

bool EndsWith(const std::string& s, const std::string& suffix) {
  return s.size() > suffix.size() &&
         s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

std::string Prefix(const std::string& client_key) {
  for (const std::string suffix : {io::kSecretKeySuffix, io::kPublicKeySuffix}) {
    if (EndsWith(client_key, suffix))
      return client_key.substr(0, client_key.size() - suffix.size());
  }
  return client_key;
}

std::string Read(const std::string& path, io::KeyFileKind kind) {
  std::string key, error;
  if (!io::ReadCurveKeyFile(path, kind, &key, &error)) throw std::runtime_error(error);
  return key;
}

}  // namespace

CurveKeyPair GenerateCurveKeyPair() {
  RequireCurve();
  char pub[41] = {}, sec[41] = {};
  if (zmq_curve_keypair(pub, sec) != 0) {
    throw std::runtime_error(std::string("zmq_curve_keypair: ") + zmq_strerror(zmq_errno()));
  }
  return {pub, sec};
}

std::string CurvePublicKey(const std::string& secret_key) {
  RequireCurve();
  if (!io::IsZ85Key(secret_key)) throw std::runtime_error("not a Z85 CurveZMQ secret key");
  char pub[41] = {};
  if (zmq_curve_public(pub, secret_key.c_str()) != 0) {
    throw std::runtime_error(std::string("zmq_curve_public: ") + zmq_strerror(zmq_errno()));
  }
  return pub;
}

CurveClientKeys LoadCurveClientKeys(const std::string& server_key_file,
                                    const std::string& client_key) {
  CurveClientKeys keys;
  keys.server_public = Read(server_key_file, io::KeyFileKind::kPublic);
  const std::string prefix = Prefix(client_key);
  keys.client_secret = Read(prefix + io::kSecretKeySuffix, io::KeyFileKind::kSecret);
  keys.client_public = CurvePublicKey(keys.client_secret);
  const std::string public_file = prefix + io::kPublicKeySuffix;
  struct stat st {};
  if (::stat(public_file.c_str(), &st) == 0 &&
      Read(public_file, io::KeyFileKind::kPublic) != keys.client_public) {
    throw std::runtime_error("'" + public_file + "' does not hold the public key of '" + prefix +
                             io::kSecretKeySuffix + "'");
  }
  return keys;
}

}  // namespace viwid::client
