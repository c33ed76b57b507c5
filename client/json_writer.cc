#include "client/json_writer.h"

#include <cmath>
#include <nlohmann/json.hpp>

#include "core/util/shortest_double.h"

namespace xrl::client {

std::string ShortestDouble(double v) {
  const std::string s = util::ShortestDouble(v);
  return std::isfinite(v) ? s : "\"" + s + "\"";
}

void JsonWriter::BeforeValue() {
  if (need_comma_) out_ += ',';
  need_comma_ = true;
}

JsonWriter& JsonWriter::BeginObject() {
  BeforeValue();
  out_ += '{';
  need_comma_ = false;
  return *this;
}

JsonWriter& JsonWriter::EndObject() {
  out_ += '}';
  need_comma_ = true;
  return *this;
}

JsonWriter& JsonWriter::BeginArray() {
  BeforeValue();
  out_ += '[';
  need_comma_ = false;
  return *this;
}

JsonWriter& JsonWriter::EndArray() {
  out_ += ']';
  need_comma_ = true;
  return *this;
}

JsonWriter& JsonWriter::Key(std::string_view key) {
  BeforeValue();
  out_ += nlohmann::json(std::string(key)).dump();
  out_ += ':';
  need_comma_ = false;
  return *this;
}

JsonWriter& JsonWriter::String(std::string_view value) {
  BeforeValue();
  out_ += nlohmann::json(std::string(value)).dump();
  return *this;
}

JsonWriter& JsonWriter::Double(double value) {
  BeforeValue();
  out_ += ShortestDouble(value);
  return *this;
}

JsonWriter& JsonWriter::Int(long long value) {
  BeforeValue();
  out_ += std::to_string(value);
  return *this;
}

JsonWriter& JsonWriter::Bool(bool value) {
  BeforeValue();
  out_ += value ? "true" : "false";
  return *this;
}

JsonWriter& JsonWriter::Null() {
  BeforeValue();
  out_ += "null";
  return *this;
}

JsonWriter& JsonWriter::Doubles(std::span<const double> values) {
  BeginArray();
  for (double v : values) Double(v);
  return EndArray();
}

JsonWriter& JsonWriter::Floats(std::span<const float> values) {
  BeginArray();
  for (float v : values) Float(v);
  return EndArray();
}

}  // namespace xrl::client
