#include "client/explanation_printer.h"

#include <cmath>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "client/job_fields.h"
#include "client/table_printer.h"

namespace xrl::client {
namespace {

// `regression`: the leaf holds the mean action per component, not class counts.
void PrintTree(const v1::TreeExplanation& tree, bool regression, std::ostream& out) {
  out << "path of tests (tree):\n";
  for (const v1::PathStep& step : tree.path()) {
    out << "  because " << step.text() << "   (node " << step.node() << ")\n";
  }
  std::vector<std::string> counts;
  for (double v : tree.leaf_value()) counts.push_back(Number(v));
  out << "  leaf node " << tree.leaf_node() << ": " << tree.leaf_samples() << " training samples, "
      << (regression ? "mean action " : "class counts ") << absl::StrJoin(counts, ", ") << "\n";
}

// `regression`: a linear student's rows give action components in the action's units.
void PrintLinear(const v1::LinearExplanation& linear, bool regression, std::ostream& out) {
  if (regression) {
    out << "contributions (linear student, raw features, action units, before clipping):\n";
  } else {
    out << "contributions (logistic regression, "
        << (linear.standardized() ? "standardised" : "raw") << " features, logit units):\n";
  }
  TablePrinter table({"ACTION", "FEATURE", "CONTRIBUTION"});
  for (const v1::ClassContribution& c : linear.contributions()) {
    table.AddRow({regression ? c.action_name() : absl::StrCat(c.action(), " ", c.action_name()),
                  regression ? "value" : "logit", Number(c.logit())});
    table.AddRow({"", "intercept", Number(c.intercept())});
    for (const v1::FeatureContribution& f : c.features()) {
      table.AddRow({"", f.name(), Number(f.contribution())});
    }
  }
  table.Print(out);
}

void PrintTeacher(const v1::TeacherExplanation& teacher, std::ostream& out) {
  if (teacher.has_value()) {
    out << "value estimate (critic): " << Number(teacher.value()) << "\n";
  } else {
    out << "value estimate: none (the teacher has no critic)\n";
  }
  if (teacher.has_margin()) {
    out << "margin (logit of the action minus the best other): " << Number(teacher.margin())
        << "\n";
  }
  if (teacher.sensitivity().empty()) return;
  if (teacher.sensitivity(0).d_action_size() > 0) {
    // Continuous actions: the derivative of each action component.
    out << "sensitivities (d action / d feature, of the clipped action):\n";
    std::vector<std::string> header = {"FEATURE"};
    for (int k = 0; k < teacher.sensitivity(0).d_action_size(); ++k) {
      header.push_back(absl::StrCat("D ACTION[", k, "]"));
    }
    header.push_back("RESOLUTION");
    TablePrinter table(header);
    for (const v1::FeatureSensitivity& s : teacher.sensitivity()) {
      std::vector<std::string> row = {s.name()};
      for (double d : s.d_action()) {
        row.push_back(s.below_resolution() ? absl::StrCat(Number(d), " (below resolution)")
                                           : Number(d));
      }
      row.resize(header.size() - 1);
      row.push_back(Number(s.resolution()));
      table.AddRow(row);
    }
    table.Print(out);
    return;
  }
  out << "sensitivities (d log p(action) / d feature, from the logits):\n";
  TablePrinter table({"FEATURE", "D LOG PROB", "RESOLUTION"});
  for (const v1::FeatureSensitivity& s : teacher.sensitivity()) {
    table.AddRow({s.name(),
                  s.below_resolution() ? absl::StrCat(Number(s.d_log_prob()), " (below resolution)")
                                       : Number(s.d_log_prob()),
                  Number(s.resolution())});
  }
  table.Print(out);
}

// Counterfactuals (students): the smallest single-feature changes, then the nearest observation.
void PrintCounterfactuals(const v1::Explanation& e, std::ostream& out) {
  if (e.counterfactuals().empty() && !e.has_nearest_counterfactual()) return;
  out << "what would change the action (smallest first; scaled = change / training std):\n";
  TablePrinter table({"FEATURE", "NEW VALUE", "CHANGE", "SCALED", "ACTION"});
  for (const v1::Counterfactual& c : e.counterfactuals()) {
    table.AddRow({c.name(), Number(c.value()), Number(c.change()), Number(c.scaled_change()),
                  c.action_name()});
  }
  table.Print(out);
  if (e.has_nearest_counterfactual()) {
    const v1::NearestCounterfactual& n = e.nearest_counterfactual();
    std::vector<std::string> changes;
    for (const v1::Counterfactual& c : n.changes()) {
      changes.push_back(absl::StrCat(c.name(), " -> ", Number(c.value())));
    }
    out << "nearest (scaled L-inf " << Number(n.distance()) << "): " << absl::StrJoin(changes, ", ")
        << " gives " << n.action_name() << "\n";
  }
}

}  // namespace

void PrintExplanation(const v1::Explanation& e, std::ostream& out) {
  // Continuous actions carry their values; action_name is then "Torque = 1.73".
  const bool continuous = e.action_values_size() > 0;
  const double p =
      e.action() >= 0 && e.action() < e.probabilities_size() ? e.probabilities(e.action()) : -1.0;
  if (continuous) {
    out << "action: " << e.action_name();
  } else {
    out << "action: " << e.action() << " (" << e.action_name() << ")";
  }
  if (p >= 0) out << ", probability " << Number(p);
  out << "\n";
  std::vector<std::string> obs;
  for (const v1::FeatureValue& f : e.observation()) {
    obs.push_back(absl::StrCat(f.name(), " = ", Number(f.value())));
  }
  out << "observation (" << e.env_id() << "): " << absl::StrJoin(obs, ", ") << "\n";
  switch (e.model_case()) {
    case v1::Explanation::kTree:
      PrintTree(e.tree(), continuous, out);
      break;
    case v1::Explanation::kLogreg:
      PrintLinear(e.logreg(), /*regression=*/false, out);
      break;
    case v1::Explanation::kLinear:
      PrintLinear(e.linear(), /*regression=*/true, out);
      break;
    case v1::Explanation::kTeacher:
      PrintTeacher(e.teacher(), out);
      break;
    case v1::Explanation::MODEL_NOT_SET:
      out << "(no model-specific explanation)\n";
      break;
  }
  PrintCounterfactuals(e, out);
}

void PrintRegions(const v1::QueryRegionsResponse& r, std::ostream& out,
                  const std::vector<std::string>& feature_names) {
  TablePrinter table({"LEAF", "ACTION", "TEACHER STATES", "IN QUERY", "BOX"});
  for (const v1::LeafRegion& leaf : r.regions()) {
    std::vector<std::string> bounds;
    for (int j = 0; j < leaf.lower_size() && j < leaf.upper_size(); ++j) {
      if (std::isinf(leaf.lower(j)) && std::isinf(leaf.upper(j))) continue;
      bounds.push_back(absl::StrCat(
          Number(leaf.lower(j)), " < ",
          j < static_cast<int>(feature_names.size()) ? feature_names[j] : absl::StrCat("x", j),
          " <= ", Number(leaf.upper(j))));
    }
    table.AddRow({absl::StrCat(leaf.leaf()), leaf.action_name(),
                  absl::StrCat(Number(100 * leaf.share_in_leaf()), "%"),
                  absl::StrCat(Number(100 * leaf.share_in_leaf_and_query()), "%"),
                  bounds.empty() ? "(whole space)" : absl::StrJoin(bounds, ", ")});
  }
  table.Print(out);
  if (r.has_chooses_action()) {
    out << "chooses the action in the box: " << (r.chooses_action() ? "yes" : "no");
    if (r.chooses_action()) {
      std::vector<std::string> w;
      for (float v : r.witness()) w.push_back(Number(v));
      out << " (e.g. at " << absl::StrJoin(w, ", ") << ")";
    }
    out << "\n";
  }
}

}  // namespace xrl::client
