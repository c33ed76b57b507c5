// A job's spec, progress and result as (name, value) rows for people: the typed fields that
// `-o table` shows per kind. Large parts (curves, per-episode returns, trees) are left to
// -o json.
#ifndef XRL_CLIENT_JOB_FIELDS_H_
#define XRL_CLIENT_JOB_FIELDS_H_

#include <google/protobuf/message.h>

#include <string>
#include <utility>
#include <vector>

#include "xrl/v1/jobs.pb.h"

namespace xrl::client {

// Field names without a prefix ("env_id", "mean_return"), in display order.
using FieldRows = std::vector<std::pair<std::string, std::string>>;

// The spec of the job's kind: references, environment, seeds, budgets, options.
FieldRows SpecRows(const v1::JobSpec& spec);
// Train: timesteps "done/total", episodes, mean_return, steps_per_second; distill: round
// "done/iterations" and the last round's figures; pipeline: children finished/total, agents.
FieldRows MetricsRows(const v1::JobMetrics& metrics);
// Train: timesteps, selected_timesteps, mean_return, wall_seconds; collect/upload: rows,
// episodes, class_counts; distill: student, method, train_accuracy, n_leaves/depth, feature
// importances by name; evaluate: episodes, mean/std/min/max return, solved, fidelity;
// pipeline: report, files, wall_seconds (its agents are PrintAgentTable's).
FieldRows ResultRows(const v1::JobResult& result);

// The environment(s) the spec names, comma-separated; "" if none.
std::string SpecEnv(const v1::JobSpec& spec);

// "%.6g": 187.312, 0.9253, 1e-05.
std::string Number(double value);

// The message's set fields as "name=value" separated by spaces, in field-number order; repeated
// fields as "name=a,b", enums by value name, nested messages as "name={...}". "" if none is set.
std::string OptionsLine(const google::protobuf::Message& message);

}  // namespace xrl::client

#endif  // XRL_CLIENT_JOB_FIELDS_H_
