// viwid keygen --output DIR [--name NAME] [--force]
#include <unistd.h>

#include <iostream>

#include "viwid/client/curve_keys.h"
#include "viwid/io/curve_keys.h"
#include "viwid/tool/args.h"
#include "viwid/tool/commands.h"

namespace viwid::tool {
namespace {

// The short host name names a machine's key pair in the daemon's log by default.
std::string DefaultName() {
  char host[256] = {};
  if (gethostname(host, sizeof(host) - 1) != 0) return "viwid";
  std::string name(host);
  name = name.substr(0, name.find('.'));
  return io::IsValidKeyName(name) ? name : "viwid";
}

}  // namespace

int CmdKeygen(int argc, char** argv) {
  ArgParser p("keygen", "--output DIR [--name NAME] [--force]",
              "Writes a CurveZMQ key pair: DIR/NAME.key (the public key, mode 0644) and\n"
              "DIR/NAME.secret (the secret key, mode 0600), Z85 text as zmq_curve_keypair\n"
              "makes it. A daemon's pair: its NAME.secret is endpoints.curve_secret_key_file,\n"
              "its NAME.key goes to the clients (--server-key). A client's pair: its\n"
              "NAME.key goes into the daemon's endpoints.curve_allowed_clients_dir, the\n"
              "client uses --client-key DIR/NAME. Existing files are never overwritten\n"
              "without --force. See docs/deployment.md, \"Remote access\".");
  p.AddOption("output", "DIR", "the directory to write the key files to (created if missing)");
  p.AddOption("name", "NAME",
              "the key pair's name: A-Z a-z 0-9 . _ - (default: the short host name)");
  p.AddFlag("force", "replace an existing key pair of that name");
  if (!p.Parse(argc, argv)) {
    std::cout << p.Help();
    return 0;
  }
  if (!p.Has("output")) throw UsageError("--output DIR is required");
  const std::string name = p.Has("name") ? p.Get("name") : DefaultName();
  if (!io::IsValidKeyName(name)) {
    throw UsageError("--name '" + name +
                     "': use 1..64 of A-Z a-z 0-9 . _ - (not starting with '.')");
  }
  const client::CurveKeyPair pair = client::GenerateCurveKeyPair();
  std::vector<std::string> written;
  std::string error;
  if (!io::WriteCurveKeyPair(p.Get("output"), name, pair.public_key, pair.secret_key,
                             p.GetFlag("force"), &written, &error)) {
    throw std::runtime_error(error);
  }
  std::cout << "wrote " << written[0] << " (the public key: give it to the other side)\n"
            << "wrote " << written[1] << " (the secret key, mode 0600: keep it on this machine)\n"
            << "public key: " << pair.public_key << "\n";
  return 0;
}

}  // namespace viwid::tool
