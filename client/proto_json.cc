#include "client/proto_json.h"

#include <google/protobuf/descriptor.h>
#include <google/protobuf/util/json_util.h>

#include <algorithm>
#include <cctype>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "client/bounded_read.h"

namespace xrl::client {
namespace {

// The value of `type` a user's `name` means: itself when it is a value name, else its upper case
// when that is one ("rollout" -> "ROLLOUT"), else the one value whose name ends in "_" and its
// upper case ("rollout" -> "Q_ESTIMATOR_ROLLOUT"); unchanged when none or several match (the
// parser then reports it).
std::string CanonicalEnumName(const google::protobuf::EnumDescriptor& type,
                              const std::string& name) {
  if (type.FindValueByName(name) != nullptr) return name;
  std::string upper = name;
  for (char& c : upper) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  if (type.FindValueByName(upper) != nullptr) return upper;
  const std::string suffix = "_" + upper;
  const google::protobuf::EnumValueDescriptor* match = nullptr;
  for (int k = 0; k < type.value_count(); ++k) {
    const std::string& v = type.value(k)->name();
    if (v.size() > suffix.size() &&
        v.compare(v.size() - suffix.size(), suffix.size(), suffix) == 0) {
      if (match != nullptr) return name;
      match = type.value(k);
    }
  }
  return match != nullptr ? match->name() : name;
}

// Rewrites the enum values of `j` (a JSON object for `type`) to their canonical names, through
// nested messages. Keys that name no field are left for the parser to refuse.
// Sets *changed when it rewrites one.
void CanonicaliseEnums(const google::protobuf::Descriptor& type, nlohmann::json* j, int depth,
                       bool* changed) {
  if (!j->is_object() || depth > 32) return;
  for (auto& [key, value] : j->items()) {
    const google::protobuf::FieldDescriptor* field = type.FindFieldByName(key);
    if (field == nullptr) field = type.FindFieldByCamelcaseName(key);
    if (field == nullptr) continue;
    auto fix = [&](nlohmann::json* v) {
      if (field->enum_type() != nullptr && v->is_string()) {
        const std::string name = v->get<std::string>();
        const std::string canonical = CanonicalEnumName(*field->enum_type(), name);
        if (canonical != name) {
          *v = canonical;
          *changed = true;
        }
      } else if (field->message_type() != nullptr && !field->is_map()) {
        CanonicaliseEnums(*field->message_type(), v, depth + 1, changed);
      }
    };
    if (field->is_repeated() && value.is_array()) {
      for (nlohmann::json& v : value) fix(&v);
    } else {
      fix(&value);
    }
  }
}

// Levenshtein distance of `a` and `b` (insertions, deletions and substitutions of one byte).
size_t EditDistance(const std::string& a, const std::string& b) {
  std::vector<size_t> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diagonal = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      const size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = up;
    }
  }
  return row[b.size()];
}

// InvalidArgumentError for the first key of `j` (a JSON object for `type`, nested messages
// included) that names no field: "<path>: unknown key (did you mean 'n_steps'?); the keys are:
// ...". OkStatus when every key names a field (values are the parser's to check).
absl::Status CheckKeys(const google::protobuf::Descriptor& type, const nlohmann::json& j,
                       const std::string& path, int depth) {
  if (!j.is_object() || depth > 32) return absl::OkStatus();
  for (const auto& [key, value] : j.items()) {
    const google::protobuf::FieldDescriptor* field = type.FindFieldByName(key);
    if (field == nullptr) field = type.FindFieldByCamelcaseName(key);
    const std::string at = path.empty() ? key : absl::StrCat(path, ".", key);
    if (field == nullptr) {
      std::vector<std::string> names;
      std::string nearest;
      size_t best = std::string::npos;
      for (int k = 0; k < type.field_count(); ++k) {
        names.push_back(type.field(k)->name());
        const size_t d = EditDistance(key, names.back());
        if (d < best) {
          best = d;
          nearest = names.back();
        }
      }
      // A suggestion only when it is plausibly the same word.
      const bool close = best <= std::max<size_t>(2, key.size() / 3);
      return absl::InvalidArgumentError(absl::StrCat(
          at, ": unknown key", close ? absl::StrCat(" (did you mean '", nearest, "'?)") : "",
          "; the keys", path.empty() ? "" : absl::StrCat(" of ", path),
          " are: ", absl::StrJoin(names, ", ")));
    }
    if (field->message_type() == nullptr || field->is_map()) continue;
    if (field->is_repeated() && value.is_array()) {
      for (const nlohmann::json& v : value) {
        if (absl::Status s = CheckKeys(*field->message_type(), v, at, depth + 1); !s.ok()) {
          return s;
        }
      }
    } else if (absl::Status s = CheckKeys(*field->message_type(), value, at, depth + 1); !s.ok()) {
      return s;
    }
  }
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<std::string> MessageToJson(const google::protobuf::Message& message) {
  google::protobuf::util::JsonPrintOptions options;
  options.preserve_proto_field_names = true;
  options.always_print_primitive_fields = true;
  std::string out;
  const auto status = google::protobuf::util::MessageToJsonString(message, &out, options);
  if (!status.ok()) {
    return absl::InternalError(absl::StrCat("cannot print ", message.GetTypeName(),
                                            " as JSON: ", std::string(status.message())));
  }
  return out;
}

absl::Status JsonToMessage(const std::string& json, google::protobuf::Message* message) {
  message->Clear();
  google::protobuf::util::JsonParseOptions options;
  options.ignore_unknown_fields = false;
  // Enum values may be given as xrlctl's lower-case names ("rollout"); text that is not JSON
  // goes to protobuf's parser as it is, for its error message.
  std::string text = json;
  nlohmann::json j = nlohmann::json::parse(json, nullptr, /*allow_exceptions=*/false);
  bool changed = false;
  if (!j.is_discarded() && j.is_object()) {
    if (absl::Status s = CheckKeys(*message->GetDescriptor(), j, "", 0); !s.ok()) return s;
    CanonicaliseEnums(*message->GetDescriptor(), &j, 0, &changed);
  }
  if (changed) {
    // Invalid UTF-8 elsewhere in the text: protobuf's parser refuses the original instead.
    try {
      text = j.dump();
    } catch (const nlohmann::json::exception&) {
      text = json;
    }
  }
  const auto status = google::protobuf::util::JsonStringToMessage(text, message, options);
  if (!status.ok()) return absl::InvalidArgumentError(std::string(status.message()));
  return absl::OkStatus();
}

absl::Status ReadJsonFile(const std::string& path, size_t max_bytes,
                          google::protobuf::Message* message) {
  absl::StatusOr<std::string> text = ReadFileAtMost(path, max_bytes);
  if (!text.ok()) return text.status();
  if (absl::Status s = JsonToMessage(*text, message); !s.ok()) {
    return absl::InvalidArgumentError(absl::StrCat(path, ": ", s.message()));
  }
  return absl::OkStatus();
}

}  // namespace xrl::client
