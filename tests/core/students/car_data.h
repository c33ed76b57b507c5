// A MountainCarContinuous-v0 dataset built by hand, shared by the students' tests.
#ifndef XRL_TESTS_CORE_STUDENTS_CAR_DATA_H_
#define XRL_TESTS_CORE_STUDENTS_CAR_DATA_H_

#include <utility>
#include <vector>

#include "core/data/dataset.h"

namespace xrl::students::fixtures {

// MountainCarContinuous-v0 rows (position, velocity) with the given actions.
inline data::ContinuousDataset CarData(const std::vector<std::pair<float, float>>& obs,
                                       const std::vector<float>& actions) {
  data::ContinuousDataset d;
  d.env_id = "MountainCarContinuous-v0";
  d.obs_dim = 2;
  d.action_dim = 1;
  for (const auto& [x, v] : obs) {
    d.obs.push_back(x);
    d.obs.push_back(v);
  }
  d.actions = actions;
  return d;
}

}  // namespace xrl::students::fixtures

#endif  // XRL_TESTS_CORE_STUDENTS_CAR_DATA_H_
