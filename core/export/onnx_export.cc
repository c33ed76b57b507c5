#include "core/export/onnx_export.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "absl/strings/str_cat.h"
#include "core/envs/registry.h"
#include "core/export/float32_threshold.h"
#include "core/export/onnx_model.h"
#include "core/export/student_env.h"

namespace xrl::exports {
namespace {

// The leaf's votes, one per class: see TreeToOnnx's contract.
std::vector<float> LeafVotes(const students::TreeNode& leaf, int num_classes) {
  std::vector<float> votes(num_classes, 0.0f);
  double total = 0.0;
  for (int c = 0; c < num_classes && c < static_cast<int>(leaf.value.size()); ++c) {
    total += leaf.value[c];
  }
  if (total > 0.0) {
    for (int c = 0; c < num_classes && c < static_cast<int>(leaf.value.size()); ++c) {
      votes[c] = static_cast<float>(leaf.value[c] / total);
    }
  }
  const int action = leaf.action;
  const float largest = *std::max_element(votes.begin(), votes.end());
  votes[action] = largest > 0.0f ? largest : 1.0f;
  // Invariant after the loop: votes[action] > votes[c] for every c != action.
  for (int c = 0; c < num_classes; ++c) {
    if (c != action && votes[c] >= votes[action]) votes[c] = std::nextafter(votes[action], 0.0f);
  }
  return votes;
}

absl::Status CheckFloat32(double v, const std::string& what) {
  if (!std::isfinite(v) || std::abs(v) > static_cast<double>(std::numeric_limits<float>::max())) {
    return absl::InvalidArgumentError(
        absl::StrCat(what, " = ", v, " is not a finite float32 value"));
  }
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<std::string> TreeToOnnx(const students::DecisionTree& tree) {
  absl::StatusOr<const envs::EnvSpec*> env = CheckTreeForExport(tree);
  if (!env.ok()) return env.status();
  const int num_classes = tree.num_actions();
  const std::vector<students::TreeNode>& nodes = tree.nodes();
  std::vector<int64_t> tree_ids, node_ids, feature_ids, true_ids, false_ids, missing;
  std::vector<float> values;
  std::vector<std::string> modes;
  std::vector<int64_t> class_tree_ids, class_node_ids, class_ids;
  std::vector<float> class_weights;
  for (int i = 0; i < static_cast<int>(nodes.size()); ++i) {
    const students::TreeNode& n = nodes[i];
    tree_ids.push_back(0);
    node_ids.push_back(i);
    missing.push_back(0);
    if (n.is_leaf()) {
      feature_ids.push_back(0);
      values.push_back(0.0f);
      modes.push_back("LEAF");
      true_ids.push_back(0);
      false_ids.push_back(0);
      const std::vector<float> votes = LeafVotes(n, num_classes);
      for (int c = 0; c < num_classes; ++c) {
        class_tree_ids.push_back(0);
        class_node_ids.push_back(i);
        class_ids.push_back(c);
        class_weights.push_back(votes[c]);
      }
    } else {
      feature_ids.push_back(n.feature);
      values.push_back(Float32AtMost(n.threshold));
      modes.push_back("BRANCH_LEQ");
      true_ids.push_back(n.left);
      false_ids.push_back(n.right);
    }
  }
  std::vector<int64_t> labels(num_classes);
  for (int c = 0; c < num_classes; ++c) labels[c] = c;

  onnx::NodeProto node;
  node.set_name("tree");
  node.set_op_type("TreeEnsembleClassifier");
  node.set_domain(kOnnxMlDomain);
  node.add_input(kObsInput);
  node.add_output(kLabelOutput);
  node.add_output(kProbabilitiesOutput);
  AddIntsAttribute(&node, "classlabels_int64s", labels);
  AddIntsAttribute(&node, "class_treeids", class_tree_ids);
  AddIntsAttribute(&node, "class_nodeids", class_node_ids);
  AddIntsAttribute(&node, "class_ids", class_ids);
  AddFloatsAttribute(&node, "class_weights", class_weights);
  AddIntsAttribute(&node, "nodes_treeids", tree_ids);
  AddIntsAttribute(&node, "nodes_nodeids", node_ids);
  AddIntsAttribute(&node, "nodes_featureids", feature_ids);
  AddFloatsAttribute(&node, "nodes_values", values);
  AddStringsAttribute(&node, "nodes_modes", modes);
  AddIntsAttribute(&node, "nodes_truenodeids", true_ids);
  AddIntsAttribute(&node, "nodes_falsenodeids", false_ids);
  AddIntsAttribute(&node, "nodes_missing_value_tracks_true", missing);
  AddStringAttribute(&node, "post_transform", "NONE");
  return SerializeClassifierModel(
      **env, "decision_tree", num_classes, std::move(node),
      absl::StrCat("xrl decision tree for ", tree.env_id(), " (", tree.num_leaves(),
                   " leaves, depth ", tree.depth(),
                   "). Thresholds are the largest float32 <= xrl's double thresholds, so "
                   "x <= t decides exactly as xrl for float32 observations."));
}

FoldedLinear FoldLogReg(const students::LogisticRegression& model) {
  const int f = model.obs_dim();
  const int num_classes = model.num_actions();
  const std::vector<int>& classes = model.classes();
  FoldedLinear out;
  out.coefficients.assign(static_cast<size_t>(num_classes) * f, 0.0);
  out.intercepts.assign(num_classes, static_cast<double>(kAbsentClassIntercept));
  // Present classes start at xrl's logit 0 (the binary model's lower class, a lone class).
  for (int c : classes) out.intercepts[c] = 0.0;
  // A lone class: xrl's logits are all 0 whatever the weights.
  if (classes.size() < 2) return out;
  const int rows = static_cast<int>(model.coef().rows());
  for (int row = 0; row < rows; ++row) {
    // The binary model's one row is the higher class's logit; multinomial rows follow classes.
    const int c = classes.size() == 2 ? classes[1] : classes[row];
    double b = model.intercept()[row];
    for (int j = 0; j < f; ++j) {
      double w = model.coef()(row, j);
      if (model.standardized()) {
        w /= model.feature_scale()[j];
        b -= w * model.feature_mean()[j];
      }
      out.coefficients[static_cast<size_t>(c) * f + j] = w;
    }
    out.intercepts[c] = b;
  }
  return out;
}

absl::StatusOr<std::string> LogRegToOnnx(const students::LogisticRegression& model) {
  absl::StatusOr<const envs::EnvSpec*> env = CheckLogRegForExport(model);
  if (!env.ok()) return env.status();
  const FoldedLinear folded = FoldLogReg(model);
  std::vector<float> coefficients, intercepts;
  for (size_t i = 0; i < folded.coefficients.size(); ++i) {
    if (absl::Status s = CheckFloat32(folded.coefficients[i], absl::StrCat("coefficient ", i));
        !s.ok()) {
      return s;
    }
    coefficients.push_back(static_cast<float>(folded.coefficients[i]));
  }
  for (size_t i = 0; i < folded.intercepts.size(); ++i) {
    if (absl::Status s = CheckFloat32(folded.intercepts[i], absl::StrCat("intercept ", i));
        !s.ok()) {
      return s;
    }
    intercepts.push_back(static_cast<float>(folded.intercepts[i]));
  }
  const int num_classes = model.num_actions();
  std::vector<int64_t> labels(num_classes);
  for (int c = 0; c < num_classes; ++c) labels[c] = c;
  onnx::NodeProto node;
  node.set_name("linear");
  node.set_op_type("LinearClassifier");
  node.set_domain(kOnnxMlDomain);
  node.add_input(kObsInput);
  node.add_output(kLabelOutput);
  node.add_output(kProbabilitiesOutput);
  AddIntsAttribute(&node, "classlabels_ints", labels);
  AddFloatsAttribute(&node, "coefficients", coefficients);
  AddFloatsAttribute(&node, "intercepts", intercepts);
  AddStringAttribute(&node, "post_transform", "SOFTMAX");
  return SerializeClassifierModel(
      **env, "logistic_regression", num_classes, std::move(node),
      absl::StrCat("xrl logistic regression for ", model.env_id(),
                   model.standardized() ? " (standardisation folded into the weights)" : "",
                   ": scores = obs * coefficients^T + intercepts, probabilities their softmax; "
                   "an action absent from training has intercept -1e30."));
}

}  // namespace xrl::exports
