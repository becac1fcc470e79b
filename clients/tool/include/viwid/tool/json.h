// A small streaming JSON writer for the tool's reports (eval results, AP
// maps, plot data). Keys keep insertion order; non-finite numbers are written
// as null (JSON has no NaN).
#pragma once

#include <string>
#include <vector>

namespace viwid::tool {

class JsonWriter {
 public:
  JsonWriter& BeginObject();
  JsonWriter& EndObject();
  JsonWriter& BeginArray();
  JsonWriter& EndArray();
  JsonWriter& Key(const std::string& key);  // inside an object, before each value
  JsonWriter& String(const std::string& s);
  JsonWriter& Number(double v);
  JsonWriter& Integer(long long v);
  JsonWriter& Bool(bool b);
  JsonWriter& Null();
  JsonWriter& NumberArray(const std::vector<double>& v);

  // The text so far (complete once every Begin has its End).
  const std::string& str() const { return out_; }

 private:
  void BeforeValue();
  void Quote(const std::string& s);
  std::string out_;
  std::vector<bool> first_;  // per open container: no element written yet
  bool after_key_ = false;
};

}  // namespace viwid::tool
