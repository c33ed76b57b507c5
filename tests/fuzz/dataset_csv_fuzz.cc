// CSV datasets as users upload them (ArtifactService.UploadDataset, xrlctl datasets upload): the
// first byte picks the environment, the rest is the CSV text. Whatever parses must hold finite
// float32 observations and survive a write and a re-read unchanged (JSON, which stores datasets,
// has no inf or NaN).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "core/data/dataset_io.h"

namespace {

// A broken invariant is a crash, so libFuzzer keeps the input.
void Check(bool ok) {
  if (!ok) std::abort();
}

bool AllFinite(const std::vector<float>& v) {
  for (float x : v) {
    if (!std::isfinite(x)) return false;
  }
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  static const char* const kEnvs[] = {"CartPole-v1", "MountainCar-v0", "Acrobot-v1", "Pendulum-v1",
                                      "MountainCarContinuous-v0"};
  const std::string env = kEnvs[data[0] % 5];
  const std::string text(reinterpret_cast<const char*>(data + 1), size - 1);
  if (data[0] % 5 < 3) {
    absl::StatusOr<xrl::data::Dataset> d = xrl::data::ParseCsv(text, env);
    if (!d.ok()) return 0;
    Check(AllFinite(d->obs));
    absl::StatusOr<xrl::data::Dataset> again = xrl::data::ParseCsv(xrl::data::FormatCsv(*d), env);
    Check(again.ok() && again->obs == d->obs && again->actions == d->actions &&
          again->episode_ids == d->episode_ids);
  } else {
    absl::StatusOr<xrl::data::ContinuousDataset> d = xrl::data::ParseCsv<xrl::rl::Box>(text, env);
    if (!d.ok()) return 0;
    Check(AllFinite(d->obs) && AllFinite(d->actions));
    absl::StatusOr<xrl::data::ContinuousDataset> again =
        xrl::data::ParseCsv<xrl::rl::Box>(xrl::data::FormatCsv(*d), env);
    Check(again.ok() && again->obs == d->obs && again->actions == d->actions &&
          again->episode_ids == d->episode_ids);
  }
  return 0;
}
