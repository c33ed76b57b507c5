#include "core/students/impurity.h"

#include <cassert>
#include <cmath>

namespace xrl::students {

absl::StatusOr<Criterion> ParseCriterion(const std::string& name) {
  if (name == "gini") return Criterion::kGini;
  if (name == "entropy") return Criterion::kEntropy;
  if (name == "squared_error") return Criterion::kSquaredError;
  return absl::InvalidArgumentError("criterion = '" + name +
                                    "' is not one of: gini, entropy, squared_error");
}

const char* CriterionName(Criterion c) {
  switch (c) {
    case Criterion::kGini:
      return "gini";
    case Criterion::kEntropy:
      return "entropy";
    case Criterion::kSquaredError:
      return "squared_error";
  }
  return "";
}

double Impurity(Criterion criterion, std::span<const double> counts, double total) {
  assert(criterion != Criterion::kSquaredError);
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
