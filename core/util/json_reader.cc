#include "core/util/json_reader.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"

namespace xrl::util {
namespace {

// Values quoted in errors are cut to this many bytes (a bad 10,000-number array stays readable).
constexpr size_t kMaxQuoted = 60;

// `v` as compact JSON for an error message; invalid UTF-8 is replaced rather than thrown on, and a
// long text is cut at a character boundary.
std::string Quote(const nlohmann::json& v) {
  std::string s = v.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  if (s.size() <= kMaxQuoted) return s;
  size_t n = kMaxQuoted - 3;
  while (n > 0 && (static_cast<unsigned char>(s[n]) & 0xC0) == 0x80) --n;
  s.resize(n);
  return s + "...";
}

// Why a conversion failed: the problem, and where below the value being converted ("[3][0]" for
// an element of a nested array; empty for the value itself). Built only on failure, so reading a
// large array allocates nothing per element.
struct Failure {
  std::string where;
  std::string problem;
};

// The conversions write *out, or return false and describe the problem in *failure.
bool Problem(absl::string_view what, const nlohmann::json& v, Failure* failure) {
  failure->problem = absl::StrCat("must be ", what, ", got ", Quote(v));
  return false;
}

bool Convert(const nlohmann::json& v, bool* out, Failure* failure) {
  if (!v.is_boolean()) return Problem("true or false", v, failure);
  *out = v.get<bool>();
  return true;
}

template <typename Int>
bool ConvertInteger(const nlohmann::json& v, Int* out, Failure* failure) {
  if (!v.is_number_integer()) return Problem("an integer", v, failure);
  // nlohmann keeps a JSON integer as uint64_t when it is non-negative and was parsed, else as
  // int64_t: compare in the stored type, so nothing wraps or truncates.
  bool in_range = false;
  if (v.is_number_unsigned()) {
    const uint64_t u = v.get<uint64_t>();
    in_range = std::in_range<Int>(u);
    if (in_range) *out = static_cast<Int>(u);
  } else {
    const int64_t s = v.get<int64_t>();
    in_range = std::in_range<Int>(s);
    if (in_range) *out = static_cast<Int>(s);
  }
  if (in_range) return true;
  return Problem(absl::StrCat("an integer in ", std::numeric_limits<Int>::min(), "..",
                              std::numeric_limits<Int>::max()),
                 v, failure);
}

bool Convert(const nlohmann::json& v, int* out, Failure* failure) {
  return ConvertInteger(v, out, failure);
}
bool Convert(const nlohmann::json& v, int64_t* out, Failure* failure) {
  return ConvertInteger(v, out, failure);
}
bool Convert(const nlohmann::json& v, uint64_t* out, Failure* failure) {
  return ConvertInteger(v, out, failure);
}

bool Convert(const nlohmann::json& v, double* out, Failure* failure) {
  if (!v.is_number()) return Problem("a number", v, failure);
  const double d = v.get<double>();
  if (!std::isfinite(d)) return Problem("a finite number", v, failure);
  *out = d;
  return true;
}

bool Convert(const nlohmann::json& v, float* out, Failure* failure) {
  double d = 0.0;
  if (!Convert(v, &d, failure)) return false;
  const float f = static_cast<float>(d);
  if (!std::isfinite(f)) return Problem("a number within float32 range", v, failure);
  *out = f;
  return true;
}

bool Convert(const nlohmann::json& v, std::string* out, Failure* failure) {
  if (!v.is_string()) return Problem("a string", v, failure);
  *out = v.get<std::string>();
  return true;
}

template <typename T>
bool Convert(const nlohmann::json& v, std::vector<T>* out, Failure* failure) {
  if (!v.is_array()) return Problem("an array", v, failure);
  std::vector<T> values;
  values.reserve(v.size());
  for (size_t i = 0; i < v.size(); ++i) {
    T element{};
    if (!Convert(v[i], &element, failure)) {
      failure->where = absl::StrCat("[", i, "]", failure->where);
      return false;
    }
    values.push_back(std::move(element));
  }
  *out = std::move(values);
  return true;
}

}  // namespace

JsonReader::JsonReader(const nlohmann::json& object, std::string path)
    : JsonReader(object, std::move(path), std::make_shared<absl::Status>()) {}

JsonReader::JsonReader(const nlohmann::json& object, std::string path,
                       std::shared_ptr<absl::Status> status)
    : object_(&object), path_(std::move(path)), status_(std::move(status)) {
  if (ok() && !object.is_object()) {
    *status_ =
        absl::InvalidArgumentError(absl::StrCat(path_.empty() ? "" : absl::StrCat(path_, ": "),
                                                "must be a JSON object, got ", Quote(object)));
  }
}

std::string JsonReader::PathOf(absl::string_view key) const {
  if (key.empty()) return path_;
  if (path_.empty()) return std::string(key);
  return absl::StrCat(path_, ".", key);
}

const nlohmann::json* JsonReader::Lookup(absl::string_view key) {
  if (std::find(asked_.begin(), asked_.end(), key) == asked_.end()) asked_.emplace_back(key);
  // Invariant: while ok(), object_ is a JSON object (the constructor checked).
  if (!ok()) return nullptr;
  const auto it = object_->find(std::string(key));
  return it == object_->end() ? nullptr : &*it;
}

template <typename T>
void JsonReader::Read(absl::string_view key, T* out) {
  if (!ReadOptional(key, out)) Fail(key, "required key is missing");
}

template <typename T>
bool JsonReader::ReadOptional(absl::string_view key, T* out) {
  const nlohmann::json* v = Lookup(key);
  if (v == nullptr) return false;
  T value{};
  if (Failure failure; !Convert(*v, &value, &failure)) {
    *status_ =
        absl::InvalidArgumentError(absl::StrCat(PathOf(key), failure.where, ": ", failure.problem));
    return false;
  }
  *out = std::move(value);
  return true;
}

JsonReader JsonReader::Object(absl::string_view key) {
  const nlohmann::json* v = Lookup(key);
  if (v == nullptr) {
    Fail(key, "required key is missing");
    // The child only ever sees the recorded error; any live JSON value will do.
    return JsonReader(*object_, PathOf(key), status_);
  }
  return JsonReader(*v, PathOf(key), status_);
}

std::vector<JsonReader> JsonReader::Objects(absl::string_view key) {
  std::vector<JsonReader> out;
  const nlohmann::json* v = Lookup(key);
  if (v == nullptr) {
    Fail(key, "required key is missing");
    return out;
  }
  if (!v->is_array()) {
    Fail(key, absl::StrCat("must be an array, got ", Quote(*v)));
    return out;
  }
  for (size_t i = 0; i < v->size() && ok(); ++i) {
    out.push_back(JsonReader((*v)[i], absl::StrCat(PathOf(key), "[", i, "]"), status_));
  }
  return out;
}

const nlohmann::json* JsonReader::Find(absl::string_view key) { return Lookup(key); }

void JsonReader::ReadHeader(absl::string_view format, int version, absl::string_view what) {
  std::string found_format;
  Read("format", &found_format);
  if (ok() && found_format != format) {
    Fail("format", absl::StrCat("must be \"", format, "\" for a ", what, " file, got \"",
                                found_format, "\""));
  }
  int64_t found_version = 0;
  Read("version", &found_version);
  if (ok() && found_version != version) {
    Fail("version", absl::StrCat("unsupported ", what, " format version ", found_version,
                                 "; this build reads ", version));
  }
}

void JsonReader::RejectUnknownKeys() {
  if (!ok()) return;
  for (const auto& [key, value] : object_->items()) {
    if (std::find(asked_.begin(), asked_.end(), key) == asked_.end()) {
      Fail(key, absl::StrCat("unknown key; known keys: ", absl::StrJoin(asked_, ", ")));
      return;
    }
  }
}

void JsonReader::Merge(absl::string_view key, const absl::Status& s) {
  if (s.ok() || !ok()) return;
  const std::string path = PathOf(key);
  *status_ = absl::Status(
      s.code(), path.empty() ? std::string(s.message()) : absl::StrCat(path, ": ", s.message()));
}

void JsonReader::Fail(absl::string_view key, absl::string_view problem) {
  if (!ok()) return;
  const std::string path = PathOf(key);
  *status_ = absl::InvalidArgumentError(path.empty() ? std::string(problem)
                                                     : absl::StrCat(path, ": ", problem));
}

// The supported types (see the header).
#define XRL_JSON_READER_TYPE(T)                             \
  template void JsonReader::Read<T>(absl::string_view, T*); \
  template bool JsonReader::ReadOptional<T>(absl::string_view, T*)

XRL_JSON_READER_TYPE(bool);
XRL_JSON_READER_TYPE(int);
XRL_JSON_READER_TYPE(int64_t);
XRL_JSON_READER_TYPE(uint64_t);
XRL_JSON_READER_TYPE(double);
XRL_JSON_READER_TYPE(float);
XRL_JSON_READER_TYPE(std::string);
XRL_JSON_READER_TYPE(std::vector<int>);
XRL_JSON_READER_TYPE(std::vector<int64_t>);
XRL_JSON_READER_TYPE(std::vector<uint64_t>);
XRL_JSON_READER_TYPE(std::vector<double>);
XRL_JSON_READER_TYPE(std::vector<float>);
XRL_JSON_READER_TYPE(std::vector<std::string>);
XRL_JSON_READER_TYPE(std::vector<std::vector<double>>);

#undef XRL_JSON_READER_TYPE

}  // namespace xrl::util
