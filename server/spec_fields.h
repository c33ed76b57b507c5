// Reading fields of a JSON job spec with errors that name the field and its allowed range.
#ifndef XRL_SERVER_SPEC_FIELDS_H_
#define XRL_SERVER_SPEC_FIELDS_H_

#include <cstdint>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <string>

#include "absl/status/statusor.h"

namespace xrl::server {

// InvalidArgumentError "<field>: <what>".
absl::Status FieldError(const std::string& field, const std::string& what);

// An integer field in [lo, hi], or `fallback` when absent.
absl::StatusOr<int64_t> IntField(const nlohmann::json& spec, const std::string& field,
                                 int64_t fallback, int64_t lo, int64_t hi);

// InvalidArgumentError unless `spec` is an object whose keys are all in `keys`.
absl::Status AllowOnly(const nlohmann::json& spec, std::initializer_list<const char*> keys);

}  // namespace xrl::server

#endif  // XRL_SERVER_SPEC_FIELDS_H_
