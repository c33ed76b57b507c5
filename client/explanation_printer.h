// `xrlctl explain` for people: the typed Explanation (models.proto) as text.
#ifndef XRL_CLIENT_EXPLANATION_PRINTER_H_
#define XRL_CLIENT_EXPLANATION_PRINTER_H_

#include <ostream>
#include <string>
#include <vector>

#include "xrl/v1/artifacts.pb.h"
#include "xrl/v1/models.pb.h"

namespace xrl::client {

// The chosen action and its probability, the observation by feature name, then per model: a
// tree's path of tests ("because <test>") and its leaf; a logistic regression's logit per action
// with each feature's contribution; a teacher's value estimate and each feature's sensitivity;
// then, for students, the counterfactuals (smallest change first) and the nearest observation of
// another action.
void PrintExplanation(const v1::Explanation& explanation, std::ostream& out);

// `xrlctl explain regions`: one row per leaf that meets the query box (action, the share of the
// teacher's states in the leaf and in leaf and box, the leaf's box), then the chooses-action answer
// when one was asked. The box names feature j by feature_names[j] when given ("Pole Angle"), else
// xj.
void PrintRegions(const v1::QueryRegionsResponse& regions, std::ostream& out,
                  const std::vector<std::string>& feature_names = {});

}  // namespace xrl::client

#endif  // XRL_CLIENT_EXPLANATION_PRINTER_H_
