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
  absl::StatusOr<std::unique_ptr<BatchEnv>> batch =
      EnvRegistry::Global().MakeBatch(env_id, num_envs);
  if (!batch.ok()) return batch.status();
  if (*batch != nullptr) {
    vec.batch_ = *std::move(batch);
    vec.spec_ = &vec.batch_->spec();
    vec.done_.reserve(num_envs);
    vec.done_seeds_.assign(num_envs, std::nullopt);
  } else {
    for (int i = 0; i < num_envs; ++i) {
      absl::StatusOr<std::unique_ptr<Env>> env = MakeEnv(env_id);
      if (!env.ok()) return env.status();
      vec.envs_.push_back(*std::move(env));
    }
    vec.spec_ = &vec.envs_.front()->spec();
  }
  vec.num_envs_ = num_envs;
  vec.obs_dim_ = vec.spec_->obs_dim();
  vec.obs_.assign(static_cast<size_t>(num_envs) * vec.obs_dim_, 0.f);
  vec.final_obs_ = vec.obs_;
  vec.results_.assign(num_envs, StepResult{});
  return vec;
}

void VectorEnv::Reset(uint64_t seed) {
  if (batch_ != nullptr) {
    std::fill(results_.begin(), results_.end(), StepResult{});
    if (!status_.ok()) return;
    std::vector<std::optional<uint64_t>> seeds(num_envs());
    for (int i = 0; i < num_envs(); ++i) seeds[i] = seed + static_cast<uint64_t>(i);
    if (absl::Status s = batch_->Reset({}, seeds, obs_); !s.ok()) Fail(std::move(s));
    return;
  }
  for (int i = 0; i < num_envs(); ++i) {
    envs_[i]->Reset(seed + static_cast<uint64_t>(i),
                    {obs_.data() + i * obs_dim_, size_t(obs_dim_)});
    results_[i] = StepResult{};
  }
}

void VectorEnv::Step(std::span<const int> actions) {
  assert(static_cast<int>(actions.size()) == num_envs());
  if (batch_ != nullptr) {
    if (status_.ok()) {
      if (absl::Status s = batch_->Step(actions, obs_, results_); !s.ok()) return Fail(s);
    }
    return AfterBatchStep();
  }
  for (int i = 0; i < num_envs(); ++i) {
    std::span<float> row(obs_.data() + i * obs_dim_, size_t(obs_dim_));
    results_[i] = envs_[i]->Step(actions[i], row);
    AfterStep(i);
  }
}

void VectorEnv::Step(std::span<const float> actions) {
  const size_t dim = static_cast<size_t>(action_dim());
  assert(actions.size() == static_cast<size_t>(num_envs()) * dim);
  if (batch_ != nullptr) {
    if (status_.ok()) {
      if (absl::Status s = batch_->Step(actions, obs_, results_); !s.ok()) return Fail(s);
    }
    return AfterBatchStep();
  }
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

void VectorEnv::AfterBatchStep() {
  if (!status_.ok()) return Fail(status_);
  done_.clear();
  for (int i = 0; i < num_envs(); ++i) {
    if (!results_[i].terminated && !results_[i].truncated) continue;
    std::copy_n(obs_.begin() + i * obs_dim_, obs_dim_, final_obs_.begin() + i * obs_dim_);
    done_.push_back(i);
  }
  if (done_.empty()) return;
  // Invariant: done_seeds_ holds num_envs() nullopts; the first done_.size() are used.
  if (absl::Status s = batch_->Reset(done_, std::span(done_seeds_).first(done_.size()), obs_);
      !s.ok()) {
    Fail(std::move(s));
  }
}

void VectorEnv::Fail(absl::Status status) {
  if (status_.ok()) status_ = std::move(status);
  for (StepResult& r : results_) r = StepResult{0.0, true, false};
}

void VectorEnv::Save(util::ByteWriter& out) const {
  if (batch_ != nullptr) {
    out.U64(0);
    out.F32s(obs_);
    return;
  }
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
  if (batch_ != nullptr) {
    return absl::FailedPreconditionError(absl::StrCat(
        "environment ", spec().id,
        " is served by another process without snapshots: training on it cannot resume from a "
        "checkpoint; restart it from zero"));
  }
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
