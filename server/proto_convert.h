// The one conversion layer between the protos (xrl.v1) and core's structs. Field by field; no
// JSON in between. Option messages carry proto3 `optional` fields: *From() starts from `base`
// (the core struct's defaults unless said otherwise) and overrides the fields that are set;
// ToProto() of an options struct sets every field (a normalised spec).
#ifndef XRL_SERVER_PROTO_CONVERT_H_
#define XRL_SERVER_PROTO_CONVERT_H_

#include <string>

#include "core/eval/evaluate.h"
#include "core/explain/counterfactual.h"
#include "core/explain/decision_explanation.h"
#include "core/explain/regions.h"
#include "core/imitation/dagger.h"
#include "core/report/report_input.h"
#include "core/rl/gaussian_ppo_config.h"
#include "core/rl/ppo_config.h"
#include "core/rl/ppo_trainer.h"
#include "core/students/cart.h"
#include "core/students/linear_regression.h"
#include "core/students/logistic_regression.h"
#include "core/students/oblique_tree.h"
#include "core/students/tree.h"
#include "core/tune/best_start.h"
#include "core/tune/tune_tree.h"
#include "server/job.h"
#include "xrl/v1/artifacts.pb.h"
#include "xrl/v1/jobs.pb.h"

namespace xrl::server {

// "bc", "dagger", "viper", "tune" (METHOD_UNSPECIFIED: "bc"); "tree", "logreg", "linear" (""
// when unspecified): the method's and the student's names, and their options' field names.
std::string MethodName(v1::Method method);
std::string StudentName(v1::Student student);

void ApplyOverrides(const v1::PpoOverrides& overrides, rl::PpoConfig* config);
// Every hyperparameter of `config` except env_id, total_timesteps and seed (TrainSpec's own).
// The Gaussian-only fields stay unset.
v1::PpoOverrides ToProto(const rl::PpoConfig& config);
// Gaussian PPO: the shared fields into config->ppo, the Gaussian-only ones into *config.
void ApplyOverrides(const v1::PpoOverrides& overrides, rl::GaussianPpoConfig* config);
// As ToProto(config.ppo), plus every Gaussian-only field.
v1::PpoOverrides ToProto(const rl::GaussianPpoConfig& config);
// The name of the first Gaussian-only field set in `overrides` ("log_std_init", ...), or "".
std::string FirstGaussianOverride(const v1::PpoOverrides& overrides);

students::CartOptions CartOptionsFrom(const v1::TreeOptions& p, students::CartOptions base = {});
v1::TreeOptions ToProto(const students::CartOptions& o);
students::ObliqueOptions ObliqueOptionsFrom(const v1::ObliqueOptions& p,
                                            students::ObliqueOptions base = {});
v1::ObliqueOptions ToProto(const students::ObliqueOptions& o);
students::LogRegOptions LogRegOptionsFrom(const v1::LogRegOptions& p,
                                          students::LogRegOptions base = {});
v1::LogRegOptions ToProto(const students::LogRegOptions& o);
// `viper` is not part of the message (it is the distill job's method) and is kept from `base`.
imitation::DaggerOptions DaggerOptionsFrom(const v1::DaggerOptions& p,
                                           imitation::DaggerOptions base);
v1::DaggerOptions ToProto(const imitation::DaggerOptions& o);
tune::TuneOptions TuneOptionsFrom(const v1::TuneOptions& p, tune::TuneOptions base = {});
v1::TuneOptions ToProto(const tune::TuneOptions& o);
// The figures of a tuning (not its tree).
v1::TuneFigures ToProto(const tune::TuneResult& r);
// The winner's figures, the whole tuning's wall time, the winning start and every start tried.
v1::TuneFigures ToProto(const tune::BestStartResult& r);

v1::TrainMetrics ToProto(const rl::TrainProgress& p);
// A round of either action kind: a discrete round's train_accuracy, or a continuous round's
// train_r_squared (train_accuracy 0); mean_weight the round's (VIPER's mean action gap, 1 for
// DAgger).
v1::DaggerRound ToProto(const imitation::DaggerRound& r);
v1::DaggerRound ToProto(const imitation::ContinuousDaggerRound& r);
v1::EvaluateResult ToProto(const eval::EvalResult& e);
// With the registry's feature and action names for the tree's environment. A classification
// tree's nodes carry their majority action and its name; a regression tree (criterion
// "squared_error") has node values the mean actions, action 0 and action_name every action
// component's name ("Torque"; joined by ", " when there are several).
template <rl::ActionSpace Space>
v1::TreeModel ToProto(const students::Tree<Space>& tree);
extern template v1::TreeModel ToProto(const students::Tree<rl::Discrete>& tree);
extern template v1::TreeModel ToProto(const students::Tree<rl::Box>& tree);
// The tree back from its summary (names are not needed); DATA_LOSS for a malformed one.
absl::StatusOr<students::DecisionTree> TreeFromProto(const v1::TreeModel& p);
v1::LogisticModel ToProto(const students::LogisticRegression& model);
// `alpha`: the L2 penalty of the fit (the model does not keep it).
v1::LinearRegressionModel ToProto(const students::LinearStudent& model, double alpha);
students::LinearRegressionOptions LinearOptionsFrom(const v1::LinearOptions& p,
                                                    students::LinearRegressionOptions base = {});
v1::LinearOptions ToProto(const students::LinearRegressionOptions& o);
v1::Explanation ToProto(const explain::DecisionExplanation& e);
v1::Explanation ToProto(const explain::ContinuousDecisionExplanation& e);
// Adds the counterfactuals (per feature, nearest, the scale) to an explanation.
void AddCounterfactuals(const explain::Counterfactuals& c, v1::Explanation* out);
v1::LeafRegion ToProto(const explain::Region& r);
// `method` is the AgentResult's method name ("" for the teacher).
v1::AgentResult ToProto(const report::AgentResult& a, const std::string& env_id);

// The job as the API shows it; without `full`, no metrics and no response.
void ToProto(const JobRecord& job, bool full, v1::Job* out);

}  // namespace xrl::server

#endif  // XRL_SERVER_PROTO_CONVERT_H_
