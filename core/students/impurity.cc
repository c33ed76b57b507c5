#include "core/students/impurity.h"

#include <cmath>

namespace xrl::students {

absl::StatusOr<Criterion> ParseCriterion(const std::string& name) {
  if (name == "gini") return Criterion::kGini;
  if (name == "entropy") return Criterion::kEntropy;
  return absl::InvalidArgumentError("criterion = '" + name + "' is not one of: gini, entropy");
}

const char* CriterionName(Criterion c) { return c == Criterion::kGini ? "gini" : "entropy"; }

double Impurity(Criterion criterion, std::span<const double> counts, double total) {
  if (criterion == Criterion::kGini) return GiniImpurity(counts, total);
  double entropy = 0.0;
  for (double c : counts) {
    if (c > 0.0) {
      const double p = c / total;
      entropy -= p * std::log2(p);
    }
  }
  return entropy;
}

}  // namespace xrl::students
