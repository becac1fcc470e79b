// Every message of the public API survives serialize -> parse unchanged, with
// every field (and every member of every oneof) set. The messages are filled
// by reflection, so fields added later are covered without editing this test.
#include <google/protobuf/descriptor.h>
#include <google/protobuf/message.h>
#include <google/protobuf/util/message_differencer.h>
#include <gtest/gtest.h>

#include <memory>
#include <string>

#include "viwid/v1/config.pb.h"
#include "viwid/v1/control.pb.h"
#include "viwid/v1/envelope.pb.h"
#include "viwid/v1/recording.pb.h"
#include "viwid/v1/status.pb.h"

namespace viwid::io {
namespace {

using google::protobuf::Descriptor;
using google::protobuf::FieldDescriptor;
using google::protobuf::Message;
using google::protobuf::Reflection;

// Sets one value (or appends one, for repeated fields) that differs from the
// default, derived from `n` so that two elements differ.
void SetValue(Message* m, const FieldDescriptor* f, int n, int variant, int depth);

// Fills every field. In each oneof, member number `variant % members` is set.
void Fill(Message* m, int variant, int depth) {
  const Descriptor* d = m->GetDescriptor();
  for (int i = 0; i < d->field_count(); ++i) {
    const FieldDescriptor* f = d->field(i);
    if (const auto* oneof = f->containing_oneof()) {
      if (oneof->field(variant % oneof->field_count()) != f) continue;
    }
    if (f->cpp_type() == FieldDescriptor::CPPTYPE_MESSAGE && depth >= 6) continue;
    const int count = f->is_repeated() ? 2 : 1;
    for (int k = 0; k < count; ++k) SetValue(m, f, i * 3 + k + 1, variant, depth);
  }
}

void SetValue(Message* m, const FieldDescriptor* f, int n, int variant, int depth) {
  const Reflection* r = m->GetReflection();
  const bool rep = f->is_repeated();
  switch (f->cpp_type()) {
    case FieldDescriptor::CPPTYPE_INT32:
      rep ? r->AddInt32(m, f, -n) : r->SetInt32(m, f, -n);
      break;
    case FieldDescriptor::CPPTYPE_INT64:
      rep ? r->AddInt64(m, f, INT64_C(1) << 40 | n) : r->SetInt64(m, f, INT64_C(1) << 40 | n);
      break;
    case FieldDescriptor::CPPTYPE_UINT32:
      rep ? r->AddUInt32(m, f, 1000u + n) : r->SetUInt32(m, f, 1000u + n);
      break;
    case FieldDescriptor::CPPTYPE_UINT64:
      rep ? r->AddUInt64(m, f, UINT64_C(1) << 50 | n) : r->SetUInt64(m, f, UINT64_C(1) << 50 | n);
      break;
    case FieldDescriptor::CPPTYPE_DOUBLE:
      rep ? r->AddDouble(m, f, 0.125 * n - 7.0) : r->SetDouble(m, f, 0.125 * n - 7.0);
      break;
    case FieldDescriptor::CPPTYPE_FLOAT:
      rep ? r->AddFloat(m, f, 0.5f * n) : r->SetFloat(m, f, 0.5f * n);
      break;
    case FieldDescriptor::CPPTYPE_BOOL:
      rep ? r->AddBool(m, f, true) : r->SetBool(m, f, true);
      break;
    case FieldDescriptor::CPPTYPE_ENUM: {
      // The last declared value: never the zero default.
      const auto* e = f->enum_type();
      const auto* v = e->value(e->value_count() - 1);
      rep ? r->AddEnum(m, f, v) : r->SetEnum(m, f, v);
      break;
    }
    case FieldDescriptor::CPPTYPE_STRING: {
      std::string s = "value " + std::to_string(n);
      if (f->type() == FieldDescriptor::TYPE_BYTES) s += std::string("\0\xff", 2);
      rep ? r->AddString(m, f, s) : r->SetString(m, f, s);
      break;
    }
    case FieldDescriptor::CPPTYPE_MESSAGE: {
      Message* sub = rep ? r->AddMessage(m, f) : r->MutableMessage(m, f);
      Fill(sub, variant + n, depth + 1);  // map entries: distinct keys via n
      break;
    }
  }
}

// True if every field that Fill sets is present.
bool AllSet(const Message& m, int variant, int depth, std::string* missing) {
  const Descriptor* d = m.GetDescriptor();
  const Reflection* r = m.GetReflection();
  for (int i = 0; i < d->field_count(); ++i) {
    const FieldDescriptor* f = d->field(i);
    if (const auto* oneof = f->containing_oneof()) {
      if (oneof->field(variant % oneof->field_count()) != f) continue;
    }
    if (f->cpp_type() == FieldDescriptor::CPPTYPE_MESSAGE && depth >= 6) continue;
    const bool present = f->is_repeated() ? r->FieldSize(m, f) > 0 : r->HasField(m, f);
    if (!present) {
      *missing = f->full_name();
      return false;
    }
    if (f->cpp_type() == FieldDescriptor::CPPTYPE_MESSAGE && !f->is_repeated() &&
        !AllSet(r->GetMessage(m, f), variant + i * 3 + 1, depth + 1, missing)) {
      return false;
    }
  }
  return true;
}

int MaxOneofMembers(const Descriptor* d) {
  int n = 1;
  for (int i = 0; i < d->oneof_decl_count(); ++i) n = std::max(n, d->oneof_decl(i)->field_count());
  return n;
}

void CheckRoundTrip(const Message& prototype) {
  const Descriptor* d = prototype.GetDescriptor();
  for (int variant = 0; variant < MaxOneofMembers(d); ++variant) {
    std::unique_ptr<Message> m(prototype.New());
    Fill(m.get(), variant, 0);
    std::string missing;
    EXPECT_TRUE(AllSet(*m, variant, 0, &missing)) << d->full_name() << ": " << missing;
    const std::string bytes = m->SerializeAsString();
    std::unique_ptr<Message> back(prototype.New());
    ASSERT_TRUE(back->ParseFromString(bytes)) << d->full_name();
    EXPECT_TRUE(google::protobuf::util::MessageDifferencer::Equals(*m, *back))
        << d->full_name() << " variant " << variant;
    EXPECT_TRUE(back->GetReflection()->GetUnknownFields(*back).empty());
  }
}

TEST(RoundTripTest, EveryMessage) {
  CheckRoundTrip(v1::Envelope());  // CsiPacket, Bearing, Odometry, PoseEstimate, MapToOdom, ApMap
  CheckRoundTrip(v1::RecordingHeader());
  CheckRoundTrip(v1::Record());
  CheckRoundTrip(v1::Status());
  CheckRoundTrip(v1::Request());  // every command
  CheckRoundTrip(v1::Reply());    // every result
  CheckRoundTrip(v1::MapFile());
  CheckRoundTrip(v1::DaemonConfig());
}

TEST(RoundTripTest, OneofVariantsCoverEveryPayload) {
  // The variants above set each payload once; check the count matches the API.
  EXPECT_EQ(MaxOneofMembers(v1::Envelope::descriptor()), 6);
  EXPECT_EQ(MaxOneofMembers(v1::Request::descriptor()), 5);
  EXPECT_EQ(MaxOneofMembers(v1::Reply::descriptor()), 3);
}

}  // namespace
}  // namespace viwid::io
