// Protobuf's JSON mapping: the one way xrlctl prints messages (-o json) and reads users' JSON
// files into messages (--config, --options).
#ifndef XRL_CLIENT_PROTO_JSON_H_
#define XRL_CLIENT_PROTO_JSON_H_

#include <google/protobuf/message.h>

#include <cstddef>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

namespace xrl::client {

// One line of compact JSON: proto field names ("n_leaves"), every scalar field printed with
// its default included, unset `optional` fields, messages and oneof members left out, enums by
// value name ("SUCCEEDED"), 64-bit integers as strings ("10000"), non-finite doubles as
// "Infinity"/"NaN". InternalError if protobuf cannot print it (e.g. a string that is not UTF-8).
absl::StatusOr<std::string> MessageToJson(const google::protobuf::Message& message);

// Parses a JSON object into `message` (cleared first). Strict: an unknown key, a value of the
// wrong type or range, or text that is not one JSON object is InvalidArgumentError whose message
// names the key, e.g. "n_stepz: unknown key (did you mean 'n_steps'?); the keys are: num_envs,
// n_steps, ..." (the nearest field name by edit distance, nested keys as "tree.max_dpth") or
// "(num_envs): invalid value "eight" for type TYPE_INT32". Both proto and lowerCamel field names
// are accepted, and enum values by their proto name ("Q_ESTIMATOR_ROLLOUT"), in lower case, or
// without the enum's prefix ("rollout").
absl::Status JsonToMessage(const std::string& json, google::protobuf::Message* message);

// JsonToMessage of the file at `path`, read with ReadFileAtMost(path, max_bytes) (whose errors
// are returned as they are); a parse error is prefixed with "<path>: ".
absl::Status ReadJsonFile(const std::string& path, size_t max_bytes,
                          google::protobuf::Message* message);

}  // namespace xrl::client

#endif  // XRL_CLIENT_PROTO_JSON_H_
