#include "client/region_query.h"

#include <cctype>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "absl/strings/string_view.h"
#include "absl/strings/strip.h"

namespace xrl::client {
namespace {

// The index J of "xJ" or "obs_J" (digits only), or -1.
int IndexName(absl::string_view name) {
  if (!absl::ConsumePrefix(&name, "obs_") && !absl::ConsumePrefix(&name, "x")) return -1;
  if (name.empty() || name.size() > 6) return -1;
  for (char c : name) {
    if (!std::isdigit(static_cast<unsigned char>(c))) return -1;
  }
  int j = -1;
  return absl::SimpleAtoi(name, &j) ? j : -1;
}

}  // namespace

absl::StatusOr<std::string> WhereByFeatureName(const std::string& where,
                                               const std::vector<std::string>& features) {
  std::vector<std::string> out;
  for (absl::string_view bound : absl::StrSplit(where, ',')) {
    const size_t op = bound.find_first_of("<>=");
    if (op == absl::string_view::npos) {
      out.emplace_back(bound);  // the server says what is wrong with it
      continue;
    }
    const absl::string_view name = absl::StripAsciiWhitespace(bound.substr(0, op));
    const int j = IndexName(name);
    if (j < 0) {
      out.emplace_back(bound);
      continue;
    }
    if (j >= static_cast<int>(features.size())) {
      return absl::InvalidArgumentError(
          absl::StrCat("--where: '", bound, "': ", name, " is past the ", features.size(),
                       " features (", absl::StrJoin(features, ", "), ")"));
    }
    out.push_back(absl::StrCat(features[j], bound.substr(op)));
  }
  return absl::StrJoin(out, ",");
}

absl::StatusOr<int> ActionIndex(const std::string& action, const std::vector<std::string>& names) {
  int index = -1;
  if (absl::SimpleAtoi(action, &index)) {
    if (index >= 0 && index < static_cast<int>(names.size())) return index;
  } else {
    for (size_t k = 0; k < names.size(); ++k) {
      if (absl::EqualsIgnoreCase(absl::StripAsciiWhitespace(action), names[k])) {
        return static_cast<int>(k);
      }
    }
  }
  std::vector<std::string> choices;
  for (size_t k = 0; k < names.size(); ++k) choices.push_back(absl::StrCat(k, " ", names[k]));
  return absl::InvalidArgumentError(absl::StrCat("--action: '", action,
                                                 "' is neither an action's name nor its index (",
                                                 absl::StrJoin(choices, ", "), ")"));
}

}  // namespace xrl::client
