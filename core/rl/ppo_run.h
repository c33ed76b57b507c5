// The iteration loop both PPO trainers (discrete and Gaussian) share: rollouts and updates until
// total_timesteps, progress reports, the best-of-evaluations selection, and resumable checkpoints
// between iterations (see train_checkpoint.h). A trainer derives from PpoRun<Itself, Teacher>
// and provides, besides its networks:
//   static constexpr std::string_view kCheckpointKind;  // "ppo", "gaussian_ppo"
//   std::string ConfigJson() const;                      // its whole configuration
//   bool CollectRollout(const util::CancelToken*);       // one rollout from current_obs_
//   std::optional<TrainProgress> Update(double progress_remaining,
//                                       const util::CancelToken*);  // the epochs over it
// (both stop early, false / nullopt, once the token is set)
//   Teacher Snapshot() const;                            // the policy as it is now
//   absl::StatusOr<eval::EvalResult> Evaluate(const Teacher&, const util::CancelToken*) const;
//   void SaveModel(util::ByteWriter&) const;             // networks and optimisers
//   void RestoreModel(util::ByteReader&);                // fails the reader on a mismatch
//   void SaveTeacher(const Teacher&, util::ByteWriter&) const;
//   std::optional<Teacher> ReadTeacher(util::ByteReader&) const;
#ifndef XRL_CORE_RL_PPO_RUN_H_
#define XRL_CORE_RL_PPO_RUN_H_

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <numeric>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/statusor.h"
#include "core/envs/vector_env.h"
#include "core/eval/evaluate.h"
#include "core/random/pcg64.h"
#include "core/rl/ppo_config.h"
#include "core/rl/running_stats.h"
#include "core/rl/train_checkpoint.h"
#include "core/rl/train_progress.h"
#include "core/util/byte_codec.h"
#include "core/util/cancel_token.h"

namespace xrl::rl {

// What a PPO run returns.
template <typename Teacher>
struct PpoRunResult {
  // The final policy, or the best evaluated one when eval_interval > 0.
  Teacher teacher;
  std::vector<TrainProgress> curve;  // one entry per iteration
  std::vector<CheckpointEval> checkpoints;
  int64_t selected_timesteps = 0;  // when the returned teacher was taken
  double wall_seconds = 0.0;       // of this run and, when resumed, the runs before it
  ResumeInfo resume;
};

template <typename Derived, typename Teacher>
class PpoRun {
 public:
  using Result = PpoRunResult<Teacher>;

  int64_t resumed_timesteps() const { return resume_.resumed_timesteps; }

  // Continues training from where it stands (the start, or a restored checkpoint) to the end.
  absl::StatusOr<Result> Run(const std::function<void(const TrainProgress&)>& on_progress,
                             const util::CancelToken* cancel,
                             const TrainCheckpointing* checkpointing) {
    start_ = std::chrono::steady_clock::now();
    const int64_t per_rollout = PerRollout();
    const int64_t iterations = Iterations();
    if (!restored_) {
      venv_.Reset(c_.seed);
      ObserveAfterStep();
    }
    for (int64_t it = iterations_done_ + 1; it <= iterations; ++it) {
      if (cancel != nullptr && cancel->cancelled()) {
        return absl::CancelledError("training cancelled");
      }
      // Inside an iteration the token is checked at every rollout step and every minibatch, so a
      // cancel takes effect within one step or one minibatch whatever the iteration's size.
      if (!derived().CollectRollout(cancel)) return absl::CancelledError("training cancelled");
      timesteps_ += per_rollout;
      const double remaining =
          std::max(0.0, 1.0 - static_cast<double>(timesteps_) / c_.total_timesteps);
      std::optional<TrainProgress> updated = derived().Update(remaining, cancel);
      if (!updated.has_value()) return absl::CancelledError("training cancelled");
      TrainProgress p = *std::move(updated);
      p.iteration = static_cast<int>(it);
      p.timesteps = timesteps_;
      p.total_timesteps = iterations * per_rollout;
      p.episodes = book_.episodes;
      if (!book_.recent_returns.empty()) {
        p.mean_return =
            std::accumulate(book_.recent_returns.begin(), book_.recent_returns.end(), 0.0) /
            book_.recent_returns.size();
        p.mean_length =
            std::accumulate(book_.recent_lengths.begin(), book_.recent_lengths.end(), 0.0) /
            book_.recent_lengths.size();
      }
      p.steps_per_second = timesteps_ / std::max(Seconds(), 1e-9);
      curve_.push_back(p);
      if (on_progress) on_progress(p);
      if (c_.eval_interval > 0 && (timesteps_ >= next_eval_ || it == iterations)) {
        while (next_eval_ <= timesteps_) next_eval_ += c_.eval_interval;
        Teacher snapshot = derived().Snapshot();
        absl::StatusOr<eval::EvalResult> e = derived().Evaluate(snapshot, cancel);
        if (!e.ok()) return e.status();
        evals_.push_back({timesteps_, e->mean});
        if (e->mean >= best_return_) {
          best_return_ = e->mean;
          best_ = std::move(snapshot);
          selected_timesteps_ = timesteps_;
        }
      }
      iterations_done_ = it;
      if (checkpointing != nullptr && checkpointing->save && checkpointing->due &&
          it < iterations && checkpointing->due()) {
        if (absl::Status s = checkpointing->save(Checkpoint()); !s.ok()) return s;
        ++resume_.saved;
      }
    }
    if (c_.eval_interval == 0 || !best_.has_value()) {  // the latter: every evaluation NaN
      best_ = derived().Snapshot();
      selected_timesteps_ = timesteps_;
    }
    return Result{*std::move(best_),   std::move(curve_), std::move(evals_),
                  selected_timesteps_, Seconds(),         resume_};
  }

  // Everything the rest of the run depends on, between two iterations.
  std::string Checkpoint() const {
    util::ByteWriter out;
    PutHeader(Derived::kCheckpointKind, derived().ConfigJson(), out);
    out.I64(iterations_done_);
    out.I64(timesteps_);
    for (uint64_t word : rng_.RawState()) out.U64(word);
    derived().SaveModel(out);
    PutObsNormalizer(normalizer_, out);
    PutRewardNormalizer(reward_normalizer_, out);
    venv_.Save(out);
    out.F32s(current_obs_);
    PutEpisodes(book_, out);
    PutCurve(curve_, out);
    PutEvals(evals_, out);
    out.F64(best_return_);
    out.I64(next_eval_);
    out.I64(selected_timesteps_);
    const bool has_best = !evals_.empty() && best_.has_value();
    out.U8(has_best ? 1 : 0);
    if (has_best) derived().SaveTeacher(*best_, out);
    out.F64(Seconds());
    return out.Take();
  }

  // Takes a Checkpoint() of the same configuration. On error this trainer is in an unspecified
  // state: make a new one.
  absl::Status Restore(std::string_view bytes) {
    util::ByteReader in(bytes, "training checkpoint");
    if (absl::Status s = CheckHeader(Derived::kCheckpointKind, derived().ConfigJson(), in);
        !s.ok()) {
      return s;
    }
    iterations_done_ = in.I64();
    timesteps_ = in.I64();
    std::array<uint64_t, 4> raw{};
    for (uint64_t& word : raw) word = in.U64();
    derived().RestoreModel(in);
    GetObsNormalizer(in, &normalizer_);
    GetRewardNormalizer(in, &reward_normalizer_);
    if (in.ok()) {
      if (absl::Status s = venv_.Restore(in); !s.ok()) return s;
    }
    in.F32sInto(current_obs_);
    GetEpisodes(in, &book_);
    curve_ = GetCurve(in);
    evals_ = GetEvals(in);
    best_return_ = in.F64();
    next_eval_ = in.I64();
    selected_timesteps_ = in.I64();
    if (in.U8() != 0) best_ = derived().ReadTeacher(in);
    prior_seconds_ = in.F64();
    if (absl::Status s = in.status(/*require_end=*/true); !s.ok()) return s;
    const std::optional<random::Pcg64> rng = random::Pcg64::FromRawState(raw);
    if (!rng.has_value() || iterations_done_ < 1 || iterations_done_ > Iterations() ||
        timesteps_ != iterations_done_ * PerRollout() ||
        static_cast<int64_t>(curve_.size()) != iterations_done_) {
      return absl::DataLossError("training checkpoint: inconsistent progress or generator");
    }
    rng_ = *rng;
    restored_ = true;
    resume_.resumed_timesteps = timesteps_;
    return absl::OkStatus();
  }

 protected:
  PpoRun(const PpoConfig& config, envs::VectorEnv venv)
      : c_(config),
        venv_(std::move(venv)),
        n_(venv_.num_envs()),
        d_(venv_.obs_dim()),
        rng_(config.seed),
        current_obs_(static_cast<size_t>(n_) * d_),
        next_eval_(config.eval_interval) {
    book_.episode_return.assign(n_, 0.0);
    book_.episode_length.assign(n_, 0);
    if (config.normalize_obs) normalizer_.emplace(d_, config.clip_obs);
    if (config.normalize_reward) reward_normalizer_.emplace(n_, config.gamma, config.clip_reward);
  }

  // Takes the vector's current observations: updates the normaliser (VecNormalize does so on
  // every reset and step) and stores the normalised copy in current_obs_.
  void ObserveAfterStep() {
    const std::span<const float> raw = venv_.observations();
    if (normalizer_.has_value()) {
      normalizer_->Update(raw, n_);
      normalizer_->Normalize(raw, current_obs_);
    } else {
      std::copy(raw.begin(), raw.end(), current_obs_.begin());
    }
  }

  // Adds environment e's step reward to its episode; an ended episode joins the last 100.
  void RecordStep(int e, double reward, bool ended) {
    book_.episode_return[e] += reward;
    ++book_.episode_length[e];
    if (!ended) return;
    book_.recent_returns.push_back(book_.episode_return[e]);
    book_.recent_lengths.push_back(book_.episode_length[e]);
    if (book_.recent_returns.size() > 100) {
      book_.recent_returns.pop_front();
      book_.recent_lengths.pop_front();
    }
    ++book_.episodes;
    book_.episode_return[e] = 0.0;
    book_.episode_length[e] = 0;
  }

  const PpoConfig c_;
  envs::VectorEnv venv_;
  const int n_;
  const int d_;
  random::Pcg64 rng_;
  std::optional<ObservationNormalizer> normalizer_;
  std::optional<RewardNormalizer> reward_normalizer_;
  std::vector<float> current_obs_;  // row-major n x d == column-major d x n

 private:
  Derived& derived() { return static_cast<Derived&>(*this); }
  const Derived& derived() const { return static_cast<const Derived&>(*this); }
  int64_t PerRollout() const { return static_cast<int64_t>(c_.n_steps) * n_; }
  int64_t Iterations() const { return (c_.total_timesteps + PerRollout() - 1) / PerRollout(); }
  // Wall time of this run and its predecessors.
  double Seconds() const {
    return prior_seconds_ +
           std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }

  // Where the run stands; a checkpoint holds all of it.
  EpisodeBook book_;
  std::vector<TrainProgress> curve_;
  std::vector<CheckpointEval> evals_;
  std::optional<Teacher> best_;  // the selected policy so far
  double best_return_ = -std::numeric_limits<double>::infinity();
  int64_t next_eval_ = 0;
  int64_t selected_timesteps_ = 0;
  int64_t iterations_done_ = 0;
  int64_t timesteps_ = 0;
  bool restored_ = false;
  double prior_seconds_ = 0.0;  // wall time of earlier runs (a resumed one's predecessors)
  ResumeInfo resume_;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

// Makes a trainer with `make`, restores checkpointing->resume_from into it when given (a fresh
// one when that fails, the error reported), tells on_resume, and runs it.
template <typename Trainer>
absl::StatusOr<typename Trainer::Result> RunResumable(
    const std::function<absl::StatusOr<std::unique_ptr<Trainer>>()>& make,
    const std::function<void(const TrainProgress&)>& on_progress, const util::CancelToken* cancel,
    const TrainCheckpointing* checkpointing) {
  absl::StatusOr<std::unique_ptr<Trainer>> trainer = make();
  if (!trainer.ok()) return trainer.status();
  const bool resume = checkpointing != nullptr && !checkpointing->resume_from.empty();
  absl::Status resume_error;
  if (resume) {
    resume_error = (*trainer)->Restore(checkpointing->resume_from);
    if (!resume_error.ok()) {
      trainer = make();
      if (!trainer.ok()) return trainer.status();
    }
    if (checkpointing->on_resume) {
      ResumeInfo info;
      info.resume_error = resume_error;
      info.resumed_timesteps = (*trainer)->resumed_timesteps();
      checkpointing->on_resume(info);
    }
  }
  absl::StatusOr<typename Trainer::Result> result =
      (*trainer)->Run(on_progress, cancel, checkpointing);
  if (result.ok()) result->resume.resume_error = resume_error;
  return result;
}

}  // namespace xrl::rl

#endif  // XRL_CORE_RL_PPO_RUN_H_
