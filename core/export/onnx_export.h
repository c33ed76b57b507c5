// Students as ONNX models (ai.onnx.ml), for runtimes outside xrl: a tree as one
// TreeEnsembleClassifier, the logistic regression as a LinearClassifier. Both read "obs" float
// [N, F] (raw observations, as the environment returns them) and write "label" int64 [N] (the
// action) and "probabilities" float [N, C] (one column per action of the environment); no ZipMap.
// IR version, opsets and metadata: onnx_model.h. The bytes are a serialised onnx.ModelProto that
// the ONNX checker accepted; the same model gives the same bytes. Thread-safe.
#ifndef XRL_CORE_EXPORT_ONNX_EXPORT_H_
#define XRL_CORE_EXPORT_ONNX_EXPORT_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "core/students/decision_tree.h"
#include "core/students/logistic_regression.h"

namespace xrl::exports {

// One tree (tree id 0) with node ids = the flat tree's indices; splits are BRANCH_LEQ on
// Float32AtMost(threshold) (so `x <= t` decides exactly as xrl for every float32 observation; NaN
// goes to the false branch, as in xrl); classlabels_int64s 0..C-1; post_transform NONE. Every leaf
// carries a vote for every class (no runtime's two-class shortcut applies): the leaf's class
// shares value[c] / sum(value) as float32, except that the leaf's action is made the unique
// largest vote (its vote raised to the largest share, every other vote at least as large lowered
// to the next float32 below it), so the label is xrl's action under any tie rule.
// InvalidArgumentError for a tree of an unknown or continuous-action environment, or one whose
// shape does not match its environment.
absl::StatusOr<std::string> TreeToOnnx(const students::DecisionTree& tree);

// Rows of the exported LinearClassifier (post_transform SOFTMAX, classlabels_ints 0..C-1): one per
// action, scores = obs * coefficients^T + intercepts. The standardisation is folded into the
// weights (w / scale, b - sum w * mean / scale, computed in double, then rounded to float32).
// The binary model's lower class gets the zero row (xrl's logit 0); an action absent from training
// gets zero weights and intercept kAbsentClassIntercept, so its probability is 0 in float32 and it
// is never the label. InvalidArgumentError as TreeToOnnx, or for a weight beyond float32's range.
absl::StatusOr<std::string> LogRegToOnnx(const students::LogisticRegression& model);

inline constexpr float kAbsentClassIntercept = -1e30f;

// The LinearClassifier's rows (num_actions x obs_dim, row-major) and intercepts in double, before
// rounding to float32: what LogRegToOnnx writes. Exposed for tests.
struct FoldedLinear {
  std::vector<double> coefficients;
  std::vector<double> intercepts;
};
FoldedLinear FoldLogReg(const students::LogisticRegression& model);

}  // namespace xrl::exports

#endif  // XRL_CORE_EXPORT_ONNX_EXPORT_H_
