// Every JSON document xrl reads back from outside: saved policies (teachers and students of both
// action kinds), datasets, and the option objects that configs and job options are made of. The
// first byte picks the reader, the rest is the text. A policy that loads must act on any finite
// observation of its width without crashing, and produce an action in range.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <vector>

#include "absl/strings/string_view.h"
#include "core/data/dataset_io.h"
#include "core/imitation/dagger.h"
#include "core/rl/gaussian_ppo_config.h"
#include "core/rl/ppo_config.h"
#include "core/students/cart.h"
#include "core/students/linear_regression.h"
#include "core/students/logistic_regression.h"
#include "core/students/policy_file.h"
#include "core/tune/tune_tree.h"
#include "core/util/json_parse.h"

namespace {

void Check(bool ok) {
  if (!ok) std::abort();
}

std::vector<float> Probe(int width, int which) {
  std::vector<float> obs(static_cast<size_t>(width));
  for (int i = 0; i < width; ++i) obs[i] = which == 0 ? 0.0f : (i % 2 ? 1e30f : -3.5f);
  return obs;
}

template <typename Options>
void ApplyAndValidate(const nlohmann::json& j) {
  Options o;
  if (ApplyJson(j, &o).ok()) (void)o.Validate();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const absl::string_view text(reinterpret_cast<const char*>(data + 1), size - 1);
  absl::StatusOr<nlohmann::json> j = xrl::util::ParseJson(text, "input");
  if (!j.ok()) return 0;
  namespace students = xrl::students;
  switch (data[0] % 12) {
    case 0: {
      absl::StatusOr<std::unique_ptr<xrl::rl::Policy>> p = students::PolicyFromJson(*j);
      if (!p.ok()) return 0;
      Check((*p)->obs_dim() > 0 && (*p)->num_actions() > 0);
      for (int which = 0; which < 2; ++which) {
        const std::vector<float> obs = Probe((*p)->obs_dim(), which);
        const int a = (*p)->Act(obs);
        Check(a >= 0 && a < (*p)->num_actions());
      }
      return 0;
    }
    case 1: {
      absl::StatusOr<std::unique_ptr<xrl::rl::ContinuousPolicy>> p =
          students::PolicyFromJson<xrl::rl::Box>(*j);
      if (!p.ok()) return 0;
      Check((*p)->obs_dim() > 0 && (*p)->action_dim() > 0);
      std::vector<float> action(static_cast<size_t>((*p)->action_dim()));
      for (int which = 0; which < 2; ++which) {
        (*p)->Act(Probe((*p)->obs_dim(), which), action);
        for (float x : action) Check(!std::isnan(x));
      }
      return 0;
    }
    case 2:
      (void)xrl::data::DatasetFromJson(*j);
      return 0;
    case 3:
      (void)xrl::data::DatasetFromJson<xrl::rl::Box>(*j);
      return 0;
    case 4:
      ApplyAndValidate<xrl::rl::PpoConfig>(*j);
      return 0;
    case 5:
      ApplyAndValidate<xrl::rl::GaussianPpoConfig>(*j);
      return 0;
    case 6:
      ApplyAndValidate<students::CartOptions>(*j);
      return 0;
    case 7:
      ApplyAndValidate<students::LogRegOptions>(*j);
      return 0;
    case 8:  // was RegressionCartOptions, now CartOptions for both kinds
      ApplyAndValidate<students::CartOptions>(*j);
      return 0;
    case 9:
      ApplyAndValidate<students::LinearRegressionOptions>(*j);
      return 0;
    case 10:
      ApplyAndValidate<xrl::imitation::DaggerOptions>(*j);
      return 0;
    default:
      ApplyAndValidate<xrl::tune::TuneOptions>(*j);
      return 0;
  }
}
