// Typed reads of a JSON object's fields: the one mechanism by which core/ reads its structs from
// files on disk and users' config files.
#ifndef XRL_CORE_UTIL_JSON_READER_H_
#define XRL_CORE_UTIL_JSON_READER_H_

#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/string_view.h"

namespace xrl::util {

// Reads the fields of one JSON object into typed variables. The first error sticks: later reads
// do nothing and status() returns it. Never throws.
//
// T is one of: bool (a JSON boolean); int, int64_t, uint64_t (a JSON integer exactly within the
// type's range: 2.0, 1e3 and "3" are not integers); double (a finite JSON number); float (a
// finite number whose nearest float is finite); std::string; std::vector<U> (a JSON array) for U
// int, int64_t, uint64_t, double, float, std::string or std::vector<double>.
//
// Errors are InvalidArgumentError "<path>: <problem>", the path naming the value from the root
// ("nodes.feature[3]: must be an integer in -2147483648..2147483647, got 2.5"). Ranges narrower
// than the C++ type's are not checked here: they belong to the struct's Validate().
//
// Copies and children share one status (each keeps its own record of the keys asked for, see
// RejectUnknownKeys). Not thread-safe.
class JsonReader {
 public:
  // `object` must outlive the reader and every reader made from it. `path` names it in errors: ""
  // for a document's root. An error unless `object` is a JSON object.
  explicit JsonReader(const nlohmann::json& object, std::string path = "");
  // A temporary would not outlive the reader.
  explicit JsonReader(nlohmann::json&& object, std::string path = "") = delete;

  // A required field: absent is an error. *out is written only on success.
  template <typename T>
  void Read(absl::string_view key, T* out);
  // An optional field: absent leaves *out unchanged. True if present and read.
  template <typename T>
  bool ReadOptional(absl::string_view key, T* out);

  // The object at `key` (required), read by the returned reader.
  JsonReader Object(absl::string_view key);
  // The objects of the array at `key` (required), one reader each.
  std::vector<JsonReader> Objects(absl::string_view key);
  // The raw value at `key`, for a value another module reads (see Merge): nullptr if absent (not
  // an error) or once an error is recorded.
  const nlohmann::json* Find(absl::string_view key);

  // For versioned files: "format" must be `format` and "version" (an integer) `version`. `what`
  // names the kind in errors ("format: must be \"xrl.decision_tree\" for a decision tree file, got
  // \"xrl.dataset\"", "version: unsupported decision tree format version 2; this build reads 1").
  void ReadHeader(absl::string_view format, int version, absl::string_view what);

  // An error naming the first key of the object that no Read, ReadOptional, Object, Objects or
  // Find has asked for, with the keys that were asked for. Call it after every read.
  void RejectUnknownKeys();

  // Records `s` (if not OK and no error is recorded yet) with its message prefixed by the path
  // of `key` and ": ", for errors of a value read elsewhere (see Find) or checked after reading.
  void Merge(absl::string_view key, const absl::Status& s);
  // Records the error "<path of key>: <problem>" (`key` empty: this object's path).
  void Fail(absl::string_view key, absl::string_view problem);

  bool ok() const { return status_->ok(); }
  const absl::Status& status() const { return *status_; }

 private:
  JsonReader(const nlohmann::json& object, std::string path, std::shared_ptr<absl::Status> status);
  // The value at `key`, remembered as asked for; nullptr if absent or if an error is recorded.
  const nlohmann::json* Lookup(absl::string_view key);
  std::string PathOf(absl::string_view key) const;

  const nlohmann::json* object_;
  std::string path_;
  std::shared_ptr<absl::Status> status_;
  std::vector<std::string> asked_;
};

}  // namespace xrl::util

#endif  // XRL_CORE_UTIL_JSON_READER_H_
