// `xrlctl explain` for people: the typed Explanation (models.proto) as text.
#ifndef XRL_CLIENT_EXPLANATION_PRINTER_H_
#define XRL_CLIENT_EXPLANATION_PRINTER_H_

#include <ostream>

#include "xrl/v1/models.pb.h"

namespace xrl::client {

// The chosen action and its probability, the observation by feature name, then per model: a
// tree's path of tests ("because <test>") and its leaf; a logistic regression's logit per action
// with each feature's contribution; a teacher's value estimate and each feature's sensitivity.
void PrintExplanation(const v1::Explanation& explanation, std::ostream& out);

}  // namespace xrl::client

#endif  // XRL_CLIENT_EXPLANATION_PRINTER_H_
