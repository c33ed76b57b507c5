#include "core/tune/mountain_car_bound.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <numbers>

#include "core/envs/mountain_car.h"

namespace xrl::tune {
namespace {

using envs::MountainCar;

constexpr double kMargin = 1e-12;  // far above the few-ulp rounding of one step's arithmetic
constexpr double kLowV = -MountainCar::kMaxSpeed;
constexpr double kHighV = MountainCar::kMaxSpeed;

struct Interval {
  double lo;
  double hi;
};

// cos(3 p) over p in [lo, hi]: the ends, and +-1 wherever 3 p crosses a multiple of pi.
Interval Cos3(double lo, double hi) {
  const double a = std::cos(3.0 * lo), b = std::cos(3.0 * hi);
  Interval r{std::min(a, b) - kMargin, std::max(a, b) + kMargin};
  for (int k = static_cast<int>(std::ceil(3.0 * lo / std::numbers::pi));
       k <= static_cast<int>(std::floor(3.0 * hi / std::numbers::pi)); ++k) {
    if (k % 2 == 0) {
      r.hi = std::max(r.hi, 1.0);
    } else {
      r.lo = std::min(r.lo, -1.0);
    }
  }
  return r;
}

int Index(double x, double low, double width, int cells) {
  const double i = std::floor((x - low) / width);
  return static_cast<int>(std::clamp(i, 0.0, static_cast<double>(cells - 1)));
}

}  // namespace

MountainCarStepBound MountainCarStepBound::Compute(int position_cells, int velocity_cells,
                                                   int cap) {
  assert(position_cells >= 2 && position_cells <= 20000);
  assert(velocity_cells >= 2 && velocity_cells <= 20000);
  assert(cap >= 1 && cap <= 60000);
  MountainCarStepBound bound(position_cells, velocity_cells, cap);
  const int np = position_cells, nv = velocity_cells;
  const double dp = (MountainCar::kMaxPosition - MountainCar::kMinPosition) / np;
  const double dv = (kHighV - kLowV) / nv;
  std::vector<Interval> cos3(np);
  for (int i = 0; i < np; ++i) {
    cos3[i] = Cos3(MountainCar::kMinPosition + i * dp - kMargin,
                   MountainCar::kMinPosition + (i + 1) * dp + kMargin);
  }
  // The box of successors of cell (i, j) under `action`, as cell index ranges; `goal` tells
  // whether the box meets the goal region.
  struct Box {
    int i0, i1, j0, j1;
    bool goal;
  };
  const auto image = [&](int i, int j, int action) {
    const double p_lo = MountainCar::kMinPosition + i * dp - kMargin;
    const double p_hi = MountainCar::kMinPosition + (i + 1) * dp + kMargin;
    const double v_lo = kLowV + j * dv - kMargin;
    const double v_hi = kLowV + (j + 1) * dv + kMargin;
    const double force = (action - 1) * MountainCar::kForce;
    // velocity + (force - g cos(3 p)), clipped to the speed limit.
    double nv_lo = v_lo + (force - MountainCar::kGravity * cos3[i].hi) - kMargin;
    double nv_hi = v_hi + (force - MountainCar::kGravity * cos3[i].lo) + kMargin;
    nv_lo = std::clamp(nv_lo, kLowV, kHighV);
    nv_hi = std::clamp(nv_hi, kLowV, kHighV);
    const double np_lo =
        std::clamp(p_lo + nv_lo - kMargin, MountainCar::kMinPosition, MountainCar::kMaxPosition);
    const double np_hi =
        std::clamp(p_hi + nv_hi + kMargin, MountainCar::kMinPosition, MountainCar::kMaxPosition);
    // The inelastic wall may set a negative velocity to 0.
    if (np_lo <= MountainCar::kMinPosition) nv_hi = std::max(nv_hi, 0.0);
    Box box;
    box.i0 = Index(np_lo, MountainCar::kMinPosition, dp, np);
    box.i1 = Index(np_hi, MountainCar::kMinPosition, dp, np);
    box.j0 = Index(nv_lo, kLowV, dv, nv);
    box.j1 = Index(nv_hi, kLowV, dv, nv);
    box.goal = np_hi >= MountainCar::kGoalPosition && nv_hi >= MountainCar::kGoalVelocity;
    return box;
  };

  std::vector<uint16_t>& distance = bound.distance_;
  distance.assign(static_cast<size_t>(np) * nv, static_cast<uint16_t>(cap + 1));
  for (int i = 0; i < np; ++i) {
    for (int j = 0; j < nv; ++j) {
      for (int a = 0; a < 3; ++a) {
        if (image(i, j, a).goal) distance[static_cast<size_t>(i) * nv + j] = 1;
      }
    }
  }
  // Layer k: cells whose box meets a cell at distance <= k - 1, counted by 2-D prefix sums.
  std::vector<int32_t> sums(static_cast<size_t>(np + 1) * (nv + 1), 0);
  const auto at = [&](int i, int j) -> int32_t& {
    return sums[static_cast<size_t>(i) * (nv + 1) + j];
  };
  for (int k = 2; k <= cap; ++k) {
    for (int i = 0; i < np; ++i) {
      for (int j = 0; j < nv; ++j) {
        at(i + 1, j + 1) = at(i, j + 1) + at(i + 1, j) - at(i, j) +
                           (distance[static_cast<size_t>(i) * nv + j] <= k - 1 ? 1 : 0);
      }
    }
    bool changed = false;
    for (int i = 0; i < np; ++i) {
      for (int j = 0; j < nv; ++j) {
        uint16_t& d = distance[static_cast<size_t>(i) * nv + j];
        if (d <= k - 1) continue;
        for (int a = 0; a < 3; ++a) {
          const Box b = image(i, j, a);
          const int32_t hits =
              at(b.i1 + 1, b.j1 + 1) - at(b.i0, b.j1 + 1) - at(b.i1 + 1, b.j0) + at(b.i0, b.j0);
          if (hits > 0) {
            d = static_cast<uint16_t>(k);
            changed = true;
            break;
          }
        }
      }
    }
    if (!changed) break;
  }
  return bound;
}

int MountainCarStepBound::MinSteps(double position, double velocity) const {
  const int np = position_cells_, nv = velocity_cells_;
  const double dp = (MountainCar::kMaxPosition - MountainCar::kMinPosition) / np;
  const double dv = (kHighV - kLowV) / nv;
  const int i0 = Index(position - 1e-6, MountainCar::kMinPosition, dp, np);
  const int i1 = Index(position + 1e-6, MountainCar::kMinPosition, dp, np);
  const int j0 = Index(velocity - 1e-7, kLowV, dv, nv);
  const int j1 = Index(velocity + 1e-7, kLowV, dv, nv);
  int best = cap_ + 1;
  for (int i = i0; i <= i1; ++i) {
    for (int j = j0; j <= j1; ++j) {
      best = std::min(best, static_cast<int>(distance_[static_cast<size_t>(i) * nv + j]));
    }
  }
  return best;
}

}  // namespace xrl::tune
