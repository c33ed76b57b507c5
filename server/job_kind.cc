#include "server/job_kind.h"

namespace xrl::server {

std::string KindName(const v1::JobSpec& spec) {
  const std::optional<JobKindId> kind = JobKindOf(spec);
  return kind.has_value() ? JobKindName(*kind) : "";
}

}  // namespace xrl::server
