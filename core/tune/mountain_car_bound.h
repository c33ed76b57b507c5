// A proven lower bound on the steps MountainCar-v0 needs to reach its goal from a state, whatever
// the actions: shortest paths in a finite abstraction of the dynamics. The state space [-1.2, 0.6]
// x [-0.07, 0.07] is cut into a grid of closed cells; from a cell, each action leads to a box
// that contains every real successor of every state of the cell (interval arithmetic on the
// environment's step, widened by 1e-12 against rounding; the wall and the clipping included).
// A cell is one step from the goal if some action's box meets {position >= 0.5, velocity >= 0};
// else its distance is 1 + the least distance among the cells its boxes meet. Since every real
// path is also a path of the abstraction, a cell's distance never exceeds the real number of
// steps from any state in it (induction on that number). Finer cells give tighter bounds.
#ifndef XRL_CORE_TUNE_MOUNTAIN_CAR_BOUND_H_
#define XRL_CORE_TUNE_MOUNTAIN_CAR_BOUND_H_

#include <cstdint>
#include <vector>

namespace xrl::tune {

// Immutable after Compute; thread-safe const methods.
class MountainCarStepBound {
 public:
  // position_cells x velocity_cells cells (each 2..20000); distances beyond `cap` (1..60000)
  // are not computed and count as cap + 1. Time and memory grow with the cell count (4M cells,
  // cap 200: a few seconds, 8 MB).
  static MountainCarStepBound Compute(int position_cells, int velocity_cells, int cap);

  // A lower bound (>= 1) on the steps until termination from every state within 1e-6 in position
  // and 1e-7 in velocity of (position, velocity) (so a float32 observation of the real state is
  // enough), at most cap + 1.
  int MinSteps(double position, double velocity) const;

  int cap() const { return cap_; }

 private:
  MountainCarStepBound(int position_cells, int velocity_cells, int cap)
      : position_cells_(position_cells), velocity_cells_(velocity_cells), cap_(cap) {}

  int position_cells_;
  int velocity_cells_;
  int cap_;
  // distance_[i * velocity_cells_ + j]: cell i in position, j in velocity.
  std::vector<uint16_t> distance_;
};

}  // namespace xrl::tune

#endif  // XRL_CORE_TUNE_MOUNTAIN_CAR_BOUND_H_
