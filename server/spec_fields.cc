#include "server/spec_fields.h"

#include "absl/strings/str_cat.h"

namespace xrl::server {

absl::Status FieldError(const std::string& field, const std::string& what) {
  return absl::InvalidArgumentError(absl::StrCat(field, ": ", what));
}

absl::StatusOr<int64_t> IntField(const nlohmann::json& spec, const std::string& field,
                                 int64_t fallback, int64_t lo, int64_t hi) {
  if (!spec.contains(field)) return fallback;
  const nlohmann::json& v = spec[field];
  if (!v.is_number_integer() || (v.is_number_unsigned() && v.get<uint64_t>() > uint64_t(hi)) ||
      (!v.is_number_unsigned() && (v.get<int64_t>() < lo || v.get<int64_t>() > hi))) {
    return FieldError(field, absl::StrCat("must be an integer in ", lo, "..", hi));
  }
  return v.get<int64_t>();
}

absl::Status AllowOnly(const nlohmann::json& spec, std::initializer_list<const char*> keys) {
  if (!spec.is_object()) return absl::InvalidArgumentError("spec must be a JSON object");
  for (const auto& [key, value] : spec.items()) {
    bool known = false;
    for (const char* k : keys) known = known || key == k;
    if (!known) return FieldError(key, "unknown field");
  }
  return absl::OkStatus();
}

}  // namespace xrl::server
