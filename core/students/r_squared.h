// The coefficient of determination, as scikit-learn's r2_score computes it.
#ifndef XRL_CORE_STUDENTS_R_SQUARED_H_
#define XRL_CORE_STUDENTS_R_SQUARED_H_

#include <span>

namespace xrl::students {

// `targets` and `predictions`: row-major n x dim. Per component 1 - SS_res / SS_tot, then the
// uniform average over components; a constant target gives 1 when predicted exactly, else 0
// (scikit-learn's convention). Precondition: equal sizes, a multiple of dim, n >= 1.
double RSquared(std::span<const double> targets, std::span<const double> predictions, int dim);

}  // namespace xrl::students

#endif  // XRL_CORE_STUDENTS_R_SQUARED_H_
