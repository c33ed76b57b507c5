#include "core/envs/vector_env.h"

#include <algorithm>
#include <cassert>

#include "absl/strings/str_cat.h"
#include "core/envs/registry.h"

namespace xrl::envs {

constexpr int kMaxEnvs = 4096;

absl::StatusOr<VectorEnv> VectorEnv::Create(std::string_view env_id, int num_envs) {
  if (num_envs < 1 || num_envs > kMaxEnvs) {
    return absl::InvalidArgumentError(
        absl::StrCat("num_envs = ", num_envs, " is out of range: allowed 1..", kMaxEnvs));
  }
  VectorEnv vec;
  for (int i = 0; i < num_envs; ++i) {
    absl::StatusOr<std::unique_ptr<Env>> env = MakeEnv(env_id);
    if (!env.ok()) return env.status();
    vec.envs_.push_back(*std::move(env));
  }
  vec.obs_dim_ = vec.envs_.front()->obs_dim();
  vec.obs_.assign(static_cast<size_t>(num_envs) * vec.obs_dim_, 0.f);
  vec.final_obs_ = vec.obs_;
  vec.results_.assign(num_envs, StepResult{});
  return vec;
}

void VectorEnv::Reset(uint64_t seed) {
  for (int i = 0; i < num_envs(); ++i) {
    envs_[i]->Reset(seed + static_cast<uint64_t>(i),
                    {obs_.data() + i * obs_dim_, size_t(obs_dim_)});
    results_[i] = StepResult{};
  }
}

void VectorEnv::Step(std::span<const int> actions) {
  assert(static_cast<int>(actions.size()) == num_envs());
  for (int i = 0; i < num_envs(); ++i) {
    std::span<float> row(obs_.data() + i * obs_dim_, size_t(obs_dim_));
    results_[i] = envs_[i]->Step(actions[i], row);
    AfterStep(i);
  }
}

void VectorEnv::Step(std::span<const float> actions) {
  const size_t dim = static_cast<size_t>(action_dim());
  assert(actions.size() == static_cast<size_t>(num_envs()) * dim);
  for (int i = 0; i < num_envs(); ++i) {
    std::span<float> row(obs_.data() + i * obs_dim_, size_t(obs_dim_));
    results_[i] = envs_[i]->Step(actions.subspan(i * dim, dim), row);
    AfterStep(i);
  }
}

void VectorEnv::AfterStep(int i) {
  if (!results_[i].terminated && !results_[i].truncated) return;
  std::span<float> row(obs_.data() + i * obs_dim_, size_t(obs_dim_));
  std::copy(row.begin(), row.end(), final_obs_.begin() + i * obs_dim_);
  envs_[i]->Reset(std::nullopt, row);
}

void VectorEnv::Save(util::ByteWriter& out) const {
  out.U64(envs_.size());
  for (const std::unique_ptr<Env>& env : envs_) {
    const EnvSnapshot s = env->Save();
    out.F64s(s.state);
    for (uint64_t word : s.rng) out.U64(word);
    out.I64(s.elapsed_steps);
    out.I64(s.max_episode_steps);
    out.U8(s.already_terminated ? 1 : 0);
  }
  out.F32s(obs_);
}

absl::Status VectorEnv::Restore(util::ByteReader& in) {
  const uint64_t n = in.U64();
  if (in.ok() && n != envs_.size()) {
    return absl::InvalidArgumentError(
        absl::StrCat("checkpoint of ", n, " environments, ", envs_.size(), " expected"));
  }
  for (size_t i = 0; i < envs_.size() && in.ok(); ++i) {
    EnvSnapshot s;
    s.state = in.F64s();
    for (uint64_t& word : s.rng) word = in.U64();
    s.elapsed_steps = static_cast<int>(in.I64());
    s.max_episode_steps = static_cast<int>(in.I64());
    s.already_terminated = in.U8() != 0;
    if (!in.ok()) break;
    if (absl::Status st = envs_[i]->Restore(s); !st.ok()) return st;
  }
  in.F32sInto(obs_);
  std::fill(final_obs_.begin(), final_obs_.end(), 0.f);
  std::fill(results_.begin(), results_.end(), StepResult{});
  return in.status();
}

}  // namespace xrl::envs
