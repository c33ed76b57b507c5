// Replays golden-format records (transition or episode lines) through xrld and compares the
// results with the record's own expected fields, exactly (==).
#ifndef XRL_CLIENT_REPLAY_H_
#define XRL_CLIENT_REPLAY_H_

#include <nlohmann/json.hpp>
#include <string>

#include "absl/status/statusor.h"
#include "client/env_api.h"

namespace xrl::client {

struct ReplayOutcome {
  // One compact JSON object: the server's results for this record (see README, env replay).
  std::string output_line;
  bool is_episode = false;
  int steps = 0;  // environment steps taken for this record
  // Number of expected values the record carried and that were compared.
  int fields_checked = 0;
  // Empty when everything compared equal; else where the first difference is, e.g.
  // "step 12: obs" or "s_next".
  std::string first_divergence;
};

// A malformed record (missing or ill-typed field) gives InvalidArgumentError naming the field; a
// server error is returned as is. A record is a transition (`s`, `a`, optional
// `already_terminated`) or an episode (`steps` with an action `a` each, plus `reset_seed` and/or
// `initial_state`). An episode's session is closed whatever happens.
absl::StatusOr<ReplayOutcome> ReplayRecord(EnvApi& env, const nlohmann::json& record);

}  // namespace xrl::client

#endif  // XRL_CLIENT_REPLAY_H_
