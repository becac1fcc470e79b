// The C++ half of the cross-language recording test (python_interop.py): reads
// a recording that Python wrote and writes one for Python to read. Skipped
// unless the Python driver sets the file names.
#include <gtest/gtest.h>

#include <cstdlib>
#include <string>
#include <vector>

#include "viwid/io/recording.h"

namespace viwid::io {
namespace {

TEST(InteropTest, ReadsPythonRecordingAndWritesOne) {
  const char* in = std::getenv("VIWID_INTEROP_IN");
  const char* out = std::getenv("VIWID_INTEROP_OUT");
  if (in == nullptr || out == nullptr) GTEST_SKIP() << "run through python_interop.py";

  v1::RecordingHeader header;
  std::vector<v1::Envelope> envelopes;
  RecordingError error;
  ASSERT_TRUE(ReadRecording(in, &header, &envelopes, &error)) << error.message;
  EXPECT_EQ(header.producer(), "python_interop.py");
  ASSERT_EQ(envelopes.size(), 2u);
  EXPECT_EQ(envelopes[0].bearing().ap_mac(), "py:01");
  EXPECT_DOUBLE_EQ(envelopes[0].bearing().azimuth_rad(), 0.5);
  EXPECT_EQ(envelopes[1].odometry().timestamp_ns(), 1700000000000000123);

  RecordingWriter writer;
  std::string message;
  v1::RecordingHeader h;
  h.set_producer("interop_test.cc");
  ASSERT_TRUE(writer.Open(out, h, &message)) << message;
  v1::Envelope e;
  e.mutable_pose()->set_timestamp_ns(42);
  e.mutable_pose()->set_num_aps(3);
  ASSERT_TRUE(writer.Append(e, &message)) << message;
  e.Clear();
  e.mutable_ap_map()->add_aps()->set_ap_mac("cc:02");
  ASSERT_TRUE(writer.Append(e, &message)) << message;
  ASSERT_TRUE(writer.Close(&message)) << message;
}

}  // namespace
}  // namespace viwid::io
