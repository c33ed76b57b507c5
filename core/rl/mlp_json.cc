#include "core/rl/mlp_json.h"

#include <string>
#include <vector>

#include "absl/strings/str_cat.h"

namespace xrl::rl {

nlohmann::json MlpToJson(const nn::Mlp& mlp) {
  const auto& p = mlp.params();
  return {{"sizes", mlp.sizes()},
          {"activation", mlp.activation() == nn::Activation::kTanh ? "tanh" : "relu"},
          {"params", std::vector<float>(p.data(), p.data() + p.size())}};
}

absl::StatusOr<nn::Mlp> MlpFromJson(util::JsonReader r) {
  std::vector<int> sizes;
  std::string activation;
  std::vector<float> params;
  r.Read("sizes", &sizes);
  r.Read("activation", &activation);
  r.Read("params", &params);
  if (r.ok() && (sizes.size() < 2 || sizes.size() > 16)) {
    r.Fail("sizes", absl::StrCat("must list 2..16 layer sizes, has ", sizes.size()));
  }
  for (size_t i = 0; i < sizes.size() && r.ok(); ++i) {
    if (sizes[i] < 1 || sizes[i] > 4096) {
      r.Fail("sizes", absl::StrCat("layer size ", sizes[i], " is out of range: allowed 1..4096"));
    }
  }
  if (r.ok() && activation != "tanh" && activation != "relu") {
    r.Fail("activation", absl::StrCat("must be \"tanh\" or \"relu\", got \"", activation, "\""));
  }
  if (!r.ok()) return r.status();
  nn::Mlp mlp(sizes.front(), std::vector<int>(sizes.begin() + 1, sizes.end() - 1), sizes.back(),
              activation == "tanh" ? nn::Activation::kTanh : nn::Activation::kRelu);
  if (static_cast<int>(params.size()) != mlp.num_params()) {
    r.Fail("params",
           absl::StrCat("has ", params.size(), " parameters, the sizes need ", mlp.num_params()));
    return r.status();
  }
  mlp.params() = Eigen::Map<const Eigen::VectorXf>(params.data(), mlp.num_params());
  return mlp;
}

bool SameMlp(const nn::Mlp& a, const nn::Mlp& b) {
  return a.sizes() == b.sizes() && a.activation() == b.activation() &&
         a.params().size() == b.params().size() && (a.params().array() == b.params().array()).all();
}

}  // namespace xrl::rl
