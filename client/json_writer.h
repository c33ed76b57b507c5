// Minimal streaming JSON writer whose doubles are in shortest round-trip form (std::to_chars), so
// values written by xrlctl parse back to the identical double and compare with ==.
#ifndef XRL_CLIENT_JSON_WRITER_H_
#define XRL_CLIENT_JSON_WRITER_H_

#include <span>
#include <string>
#include <string_view>

namespace xrl::client {

// Shortest decimal that round-trips, always with a '.' or exponent ("1.0", "1e-05").
// Non-finite values, which JSON cannot hold, become the strings "inf", "-inf" and "nan".
std::string ShortestDouble(double v);

// Builds one compact JSON value. The caller must balance Begin/End calls and give every Key a
// value; the writer does not check.
class JsonWriter {
 public:
  JsonWriter& BeginObject();
  JsonWriter& EndObject();
  JsonWriter& BeginArray();
  JsonWriter& EndArray();
  // Object member name; must be followed by exactly one value.
  JsonWriter& Key(std::string_view key);
  JsonWriter& String(std::string_view value);
  JsonWriter& Double(double value);
  // A float written as its exact double value.
  JsonWriter& Float(float value) { return Double(static_cast<double>(value)); }
  JsonWriter& Int(long long value);
  JsonWriter& Bool(bool value);
  JsonWriter& Null();
  JsonWriter& Doubles(std::span<const double> values);
  JsonWriter& Floats(std::span<const float> values);

  const std::string& str() const { return out_; }

 private:
  void BeforeValue();

  std::string out_;
  bool need_comma_ = false;
};

}  // namespace xrl::client

#endif  // XRL_CLIENT_JSON_WRITER_H_
