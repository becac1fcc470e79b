// Uses the installed viwid client: resolves the default endpoints, builds and
// serializes an odometry envelope, connects a publisher and asks a (missing)
// daemon for its status with a short timeout. Exit 0 when all of that works.
#include <viwid/client/control.h>
#include <viwid/client/endpoints.h>
#include <viwid/client/publisher.h>
#include <viwid/v1/envelope.pb.h>

#include <cstdio>

int main(int argc, char** argv) {
  const viwid::client::Endpoints eps =
      argc > 1 ? viwid::client::EndpointsInRuntimeDir(argv[1]) : viwid::client::DefaultEndpoints();
  viwid::v1::Envelope e;
  e.mutable_odometry()->set_timestamp_ns(1700000000000000000);
  e.mutable_odometry()->mutable_pose()->mutable_orientation()->set_w(1.0);
  if (e.SerializeAsString().empty()) return 1;
  viwid::client::Publisher pub(eps.input);
  if (!pub.Send(e, 100)) return 2;
  viwid::client::ControlOptions o;
  o.timeout_ms = 50;
  o.attempts = 1;
  viwid::client::ControlClient control(eps.control, o);
  const auto status = control.Status();  // no daemon there: an error, not a hang
  if (status.ok()) return 3;
  std::printf("consumer ok: %s (%s)\n", eps.input.c_str(), status.error().c_str());
  return 0;
}
