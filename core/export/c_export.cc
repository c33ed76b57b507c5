#include "core/export/c_export.h"

#include <cctype>
#include <charconv>
#include <cmath>
#include <limits>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_replace.h"
#include "core/export/float32_threshold.h"
#include "core/export/onnx_model.h"
#include "core/export/student_env.h"
#include "core/util/shortest_double.h"

namespace xrl::exports {
namespace {

constexpr size_t kMaxNameLength = 64;

absl::Status CheckName(absl::string_view name) {
  absl::Status s = ValidateCName(name);
  if (s.ok()) return s;
  return absl::InvalidArgumentError(absl::StrCat("name: ", s.message()));
}

// Text safe inside a /* */ comment.
std::string CommentText(absl::string_view text) {
  return absl::StrReplaceAll(text, {{"*/", "* /"}, {"/*", "/ *"}});
}

// A float32 constant that C parses back to exactly `v` ("0.00159703f", "-1e+38f", "1.0f");
// infinities as a division the compiler folds (C99 has INFINITY only in <math.h>).
std::string FloatLiteral(float v) {
  if (std::isinf(v)) return v > 0 ? "(1.0f / 0.0f)" : "(-1.0f / 0.0f)";
  char buffer[64];
  // Invariant: std::to_chars without a precision writes the shortest round-trip form.
  const std::to_chars_result r = std::to_chars(buffer, buffer + sizeof(buffer), v);
  std::string text(buffer, r.ptr);
  if (text.find_first_of(".e") == std::string::npos) text += ".0";
  return text + "f";
}

// A double constant that C parses back to exactly `v`. Precondition: v is finite.
std::string DoubleLiteral(double v) { return util::ShortestDouble(v); }

std::string Header(const envs::EnvSpec& env, absl::string_view what) {
  std::string out =
      absl::StrCat("/* ", CommentText(what), " for ", env.id, ", exported by xrl ", XrlVersion(),
                   ".\n * Input obs[0..", env.obs_dim() - 1,
                   "]: the raw float32 observation, as the environment returns it:\n");
  for (int j = 0; j < env.obs_dim(); ++j) {
    absl::StrAppend(&out, " *   obs[", j, "]: ", CommentText(env.observation_names[j]), "\n");
  }
  absl::StrAppend(&out, " * Returns the action:\n");
  for (int a = 0; a < env.num_actions(); ++a) {
    absl::StrAppend(&out, " *   ", a, ": ", CommentText(env.action_names[a]), "\n");
  }
  return out;
}

// Appends node `i` and its subtree at `indent` levels. Precondition: CheckTreeForExport passed
// (so the recursion ends within kMaxExportDepth levels).
void AppendNode(const students::DecisionTree& tree, const envs::EnvSpec& env, int i, int indent,
                std::string* out) {
  const students::TreeNode& n = tree.nodes()[i];
  const std::string pad(2 * indent, ' ');
  if (n.is_leaf()) {
    absl::StrAppend(out, pad, "return ", n.action, "; /* ", CommentText(env.action_names[n.action]),
                    " */\n");
    return;
  }
  absl::StrAppend(
      out, pad, "if (obs[", n.feature, "] <= ", FloatLiteral(Float32AtMost(n.threshold)), ") { /* ",
      CommentText(env.observation_names[n.feature]), " <= ", DoubleLiteral(n.threshold), " */\n");
  AppendNode(tree, env, n.left, indent + 1, out);
  absl::StrAppend(out, pad, "} else {\n");
  AppendNode(tree, env, n.right, indent + 1, out);
  absl::StrAppend(out, pad, "}\n");
}

}  // namespace

absl::Status ValidateCName(absl::string_view name) {
  bool ok = !name.empty() && name.size() <= kMaxNameLength;
  for (char c : name) {
    const unsigned char u = static_cast<unsigned char>(c);
    ok = ok && u < 128 && (std::isalnum(u) || c == '_');
  }
  if (ok) return absl::OkStatus();
  return absl::InvalidArgumentError(
      absl::StrCat("'", name, "' is not a C identifier suffix: 1..64 characters of [A-Za-z0-9_]"));
}

std::string CName(absl::string_view text) {
  std::string out;
  for (char c : text) {
    if (out.size() == kMaxNameLength) break;
    const unsigned char u = static_cast<unsigned char>(c);
    out += std::isalnum(u) && u < 128 ? static_cast<char>(std::tolower(u)) : '_';
  }
  return out.empty() ? "policy" : out;
}

absl::StatusOr<std::string> TreeToC(const students::DecisionTree& tree, absl::string_view name) {
  if (absl::Status s = CheckName(name); !s.ok()) return s;
  absl::StatusOr<const envs::EnvSpec*> env = CheckTreeForExport(tree);
  if (!env.ok()) return env.status();
  std::string out = Header(**env, "xrl decision tree");
  absl::StrAppend(&out, " * ", tree.num_leaves(), " leaves, depth ", tree.depth(),
                  ". Thresholds are float32: the largest float32 <= xrl's double threshold\n"
                  " * (in the comments), so obs[j] <= t decides exactly as xrl does.\n"
                  " * C99; no allocation, no libm. */\n");
  absl::StrAppend(&out, "int xrl_policy_", name, "(const float obs[", (*env)->obs_dim(), "]) {\n");
  AppendNode(tree, **env, 0, 1, &out);
  absl::StrAppend(&out, "}\n");
  return out;
}

absl::StatusOr<std::string> LogRegToC(const students::LogisticRegression& model,
                                      absl::string_view name) {
  if (absl::Status s = CheckName(name); !s.ok()) return s;
  absl::StatusOr<const envs::EnvSpec*> env = CheckLogRegForExport(model);
  if (!env.ok()) return env.status();
  const int f = model.obs_dim();
  const std::vector<int>& classes = model.classes();
  const int k = static_cast<int>(classes.size());
  std::string out = Header(**env, "xrl logistic regression");
  absl::StrAppend(&out,
                  " * The logits of the classes seen in training (xrl's arithmetic, in double;\n"
                  " * the binary model's lower class has logit 0); the first largest wins.\n"
                  " * C99; no allocation, no libm. */\n");
  absl::StrAppend(&out, "int xrl_policy_", name, "(const float obs[", f, "]) {\n");
  if (k == 1) {
    absl::StrAppend(&out, "  (void)obs;\n  return ", classes[0], "; /* ",
                    CommentText((*env)->action_names[classes[0]]), ": the only class seen */\n}\n");
    return out;
  }
  // x: the (standardised) features, as LogisticRegression::Transform computes them.
  absl::StrAppend(&out, "  double x[", f, "];\n");
  for (int j = 0; j < f; ++j) {
    if (model.standardized()) {
      absl::StrAppend(&out, "  x[", j, "] = ((double)obs[", j, "] - ",
                      DoubleLiteral(model.feature_mean()[j]), ") / ",
                      DoubleLiteral(model.feature_scale()[j]), "; /* ",
                      CommentText((*env)->observation_names[j]), ", standardised */\n");
    } else {
      absl::StrAppend(&out, "  x[", j, "] = (double)obs[", j, "]; /* ",
                      CommentText((*env)->observation_names[j]), " */\n");
    }
  }
  absl::StrAppend(&out, "  static const int kClasses[", k, "] = {");
  for (int c = 0; c < k; ++c) absl::StrAppend(&out, c > 0 ? ", " : "", classes[c]);
  absl::StrAppend(&out, "};\n  double logit[", k, "];\n");
  if (k == 2) absl::StrAppend(&out, "  logit[0] = 0.0;\n");
  for (int row = 0; row < model.coef().rows(); ++row) {
    const int c = k == 2 ? 1 : row;
    absl::StrAppend(&out, "  logit[", c, "] = /* ", CommentText((*env)->action_names[classes[c]]),
                    " */\n      ");
    for (int j = 0; j < f; ++j) {
      absl::StrAppend(&out, j > 0 ? " + " : "", DoubleLiteral(model.coef()(row, j)), " * x[", j,
                      "]");
    }
    absl::StrAppend(&out, " + ", DoubleLiteral(model.intercept()[row]), ";\n");
  }
  absl::StrAppend(&out, "  int best = 0;\n  for (int c = 1; c < ", k,
                  "; ++c) {\n    if (logit[c] > logit[best]) best = c;\n  }\n"
                  "  return kClasses[best];\n}\n");
  return out;
}

}  // namespace xrl::exports
