// What `explain regions` accepts besides the server's query syntax: the names its BOX column
// prints (x0, x3; obs_0 as in CSV headers) in --where, and action names in --action.
#ifndef XRL_CLIENT_REGION_QUERY_H_
#define XRL_CLIENT_REGION_QUERY_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"

namespace xrl::client {

// `where` ("x3>0.1,Cart Position<=0") with every bound whose name is xJ or obs_J (J an index
// of `features`) renamed to features[J]; feature names themselves are kept as they are (the
// server reads them). InvalidArgumentError naming the bound for an index past the features.
absl::StatusOr<std::string> WhereByFeatureName(const std::string& where,
                                               const std::vector<std::string>& features);

// `action` as an index of `names`: a decimal index, or a name compared without regard to case
// ("push right", "Push Right"). InvalidArgumentError listing the names otherwise.
absl::StatusOr<int> ActionIndex(const std::string& action, const std::vector<std::string>& names);

}  // namespace xrl::client

#endif  // XRL_CLIENT_REGION_QUERY_H_
