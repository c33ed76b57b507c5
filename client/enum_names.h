// The names xrlctl uses for the proto enums on its command line and in tables. -o json prints
// the proto value names instead ("METHOD_DAGGER").
#ifndef XRL_CLIENT_ENUM_NAMES_H_
#define XRL_CLIENT_ENUM_NAMES_H_

#include <string>
#include <string_view>
#include <vector>

#include "absl/status/statusor.h"
#include "xrl/v1/jobs.pb.h"

namespace xrl::client {

// "QUEUED", "RUNNING", "SUCCEEDED", "FAILED", "CANCELLED" (the proto names); "UNSPECIFIED".
std::string StateName(v1::JobState state);
// "tree", "logreg", "linear"; "-" for STUDENT_UNSPECIFIED or an unknown value.
std::string StudentName(v1::Student student);
// "bc", "dagger", "viper", "tune"; "-" for METHOD_UNSPECIFIED (a teacher) or an unknown value.
std::string MethodName(v1::Method method);
// "basic", "full"; "-" otherwise.
std::string ViewName(v1::JobView view);
// "critic", "rollout" (VIPER's Q estimators); "-" otherwise.
std::string QEstimatorName(v1::QEstimator q);

// The inverses, for the names above only (not "-"); InvalidArgumentError listing the allowed
// names otherwise.
absl::StatusOr<v1::JobState> ParseState(std::string_view name);
absl::StatusOr<v1::Student> ParseStudent(std::string_view name);
absl::StatusOr<v1::Method> ParseMethod(std::string_view name);
absl::StatusOr<v1::JobView> ParseView(std::string_view name);
absl::StatusOr<v1::QEstimator> ParseQEstimator(std::string_view name);

// The accepted names, in the enums' order (for CLI::IsMember and help texts).
std::vector<std::string> StateNames();
std::vector<std::string> StudentNames();
std::vector<std::string> MethodNames();
std::vector<std::string> ViewNames();
std::vector<std::string> QEstimatorNames();
// The job kinds' names (Job.kind, ListJobsRequest.kind): train, collect, distill, evaluate,
// pipeline, upload, import. Strings on the wire, not an enum: the server's JobKindName.
std::vector<std::string> JobKindNames();

}  // namespace xrl::client

#endif  // XRL_CLIENT_ENUM_NAMES_H_
