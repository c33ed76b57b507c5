#include "core/students/feature_order.h"

#include <algorithm>
#include <cassert>
#include <numeric>
#include <utility>

#include "absl/strings/str_cat.h"

namespace xrl::students {

absl::Status ValidateRandomState(int64_t random_state) {
  if (random_state < 0 || random_state > 4294967295) {
    return absl::InvalidArgumentError(
        absl::StrCat("random_state = ", random_state, " is out of range: allowed 0..4294967295"));
  }
  return absl::OkStatus();
}

FeatureOrder::FeatureOrder(int num_features, uint32_t random_state)
    : FeatureOrder(num_features, random::SklearnRandR::ForRandomState(random_state)) {}

FeatureOrder::FeatureOrder(int num_features, random::SklearnRandR rng)
    : rng_(rng),
      num_features_(num_features),
      features_(num_features),
      constant_features_(num_features) {
  assert(num_features > 0);
  std::iota(features_.begin(), features_.end(), 0);
}

void FeatureOrder::BeginNode(int known_constants) {
  assert(known_constants >= 0 && known_constants <= num_features_);
  f_i_ = num_features_;
  visited_ = 0;
  found_constants_ = 0;
  drawn_constants_ = 0;
  known_constants_ = known_constants;
  total_constants_ = known_constants;
  pending_ = -1;
}

// A feature returned by Next() and not marked constant was evaluated: it joins the drawn,
// non-constant block at the end.
void FeatureOrder::SettlePending() {
  if (pending_ < 0) return;
  --f_i_;
  std::swap(features_[f_i_], features_[pending_]);
  pending_ = -1;
}

int FeatureOrder::Next() {
  SettlePending();
  // With max_features = num_features the visit limit of scikit-learn's loop never binds before
  // the first condition; it is kept so the loop reads as scikit-learn's.
  while (f_i_ > total_constants_ &&
         (visited_ < num_features_ || visited_ <= found_constants_ + drawn_constants_)) {
    ++visited_;
    int f_j = static_cast<int>(rng_.RandInt(drawn_constants_, f_i_ - found_constants_));
    if (f_j < known_constants_) {
      // A known constant: move it to the drawn block and draw again.
      std::swap(features_[drawn_constants_], features_[f_j]);
      ++drawn_constants_;
      continue;
    }
    f_j += found_constants_;  // now in [total_constants_, f_i_)
    pending_ = f_j;
    return features_[f_j];
  }
  return -1;
}

void FeatureOrder::MarkConstant() {
  assert(pending_ >= 0);
  std::swap(features_[pending_], features_[total_constants_]);
  ++found_constants_;
  ++total_constants_;
  pending_ = -1;
}

int FeatureOrder::EndNode() {
  SettlePending();
  // The known constants go back to the order their ancestors found them in (siblings and
  // children rely on it), and the ones found here are recorded after them.
  std::copy(constant_features_.begin(), constant_features_.begin() + known_constants_,
            features_.begin());
  std::copy(features_.begin() + known_constants_,
            features_.begin() + known_constants_ + found_constants_,
            constant_features_.begin() + known_constants_);
  return total_constants_;
}

}  // namespace xrl::students
