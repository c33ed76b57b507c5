// The tree criteria (classification: Gini, entropy; regression: squared error) and the node
// impurity of a (weighted) class distribution, as scikit-learn's tree criteria define them.
#ifndef XRL_CORE_STUDENTS_IMPURITY_H_
#define XRL_CORE_STUDENTS_IMPURITY_H_

#include <span>
#include <string>

#include "absl/status/statusor.h"

namespace xrl::students {

// kGini and kEntropy rank classification splits; kSquaredError regression splits (the mean squared
// error around each node's mean target, which FitCart computes with scikit-learn's running sums).
enum class Criterion { kGini, kEntropy, kSquaredError };

// "gini", "entropy" or "squared_error"; anything else is InvalidArgumentError naming the allowed
// values.
absl::StatusOr<Criterion> ParseCriterion(const std::string& name);
const char* CriterionName(Criterion c);

// counts: weighted count per class; total: their sum (> 0). `criterion` is kGini or kEntropy.
// Gini: 1 - sum_k (c_k / total)^2. Entropy: -sum_k p_k log2 p_k (base 2, as scikit-learn).
// Pure node = 0; k equally likely classes: Gini 1 - 1/k, entropy log2 k.
double Impurity(Criterion criterion, std::span<const double> counts, double total);

// The Gini case of Impurity. (CART's split search computes the same arithmetic itself, for all
// candidate positions at once.)
inline double GiniImpurity(std::span<const double> counts, double total) {
  double sq = 0.0;
  for (double c : counts) sq += c * c;
  return 1.0 - sq / (total * total);
}

}  // namespace xrl::students

#endif  // XRL_CORE_STUDENTS_IMPURITY_H_
