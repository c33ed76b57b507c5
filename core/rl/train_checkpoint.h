// Resumable training: what a trainer is given to save and resume checkpoints, and the codec
// pieces the trainers' checkpoints share. A checkpoint is taken between iterations and holds
// everything the rest of the run depends on (networks, optimiser moments, normaliser statistics,
// generator and environment states, episode bookkeeping, the curve so far), as exact bits, so a
// resumed run ends with the same model, bit for bit, as one never interrupted.
#ifndef XRL_CORE_RL_TRAIN_CHECKPOINT_H_
#define XRL_CORE_RL_TRAIN_CHECKPOINT_H_

#include <Eigen/Dense>
#include <deque>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/status.h"
#include "core/nn/adam.h"
#include "core/rl/running_stats.h"
#include "core/rl/train_progress.h"
#include "core/util/byte_codec.h"

namespace xrl::rl {

// How a run used its checkpointing, reported with the trained model.
struct ResumeInfo {
  int64_t resumed_timesteps = 0;  // the checkpoint's timesteps when it resumed; 0 when it did not
  absl::Status resume_error;      // why resume_from was not used (OK when it was, or was empty)
  int saved = 0;                  // checkpoints saved by this run
};

// Given to a trainer by its caller (xrld's train jobs). Every member may be empty/null.
struct TrainCheckpointing {
  // A checkpoint an earlier run of the same configuration saved; empty starts afresh. One that
  // cannot be used (damaged, another configuration or format) is not an error: training starts
  // afresh and the result's resume_error says why.
  std::string resume_from;
  // Asked after every iteration whether to save one now (e.g. "S seconds since the last").
  std::function<bool()> due;
  // Receives the checkpoint's bytes; an error stops training with it.
  std::function<absl::Status(std::string bytes)> save;
  // Called once, before the first iteration, when resume_from was given: whether it was used.
  std::function<void(const ResumeInfo&)> on_resume;
  // What else the run depends on that its own configuration does not say (DAgger: the student's
  // options), as text; a checkpoint saved with another is not used.
  std::string context;
};

// The header every checkpoint starts with: a magic string, the trainer's `kind` and the
// configuration's JSON text. CheckHeader fails the reader (DataLoss) on a damaged header and
// returns FailedPrecondition when the kind or the configuration differ.
void PutHeader(std::string_view kind, std::string_view config_json, util::ByteWriter& out);
absl::Status CheckHeader(std::string_view kind, std::string_view config_json, util::ByteReader& in);

// Pieces. Get* fail the reader (its status() says why) on a size or range mismatch and then
// leave the target unchanged.
void PutAdam(const nn::Adam& adam, util::ByteWriter& out);
void GetAdam(util::ByteReader& in, nn::Adam* adam);
void PutParams(const Eigen::VectorXf& params, util::ByteWriter& out);
void GetParams(util::ByteReader& in, Eigen::VectorXf* params);  // same size required
void PutStats(const RunningMeanStd& stats, util::ByteWriter& out);
void GetStats(util::ByteReader& in, RunningMeanStd* stats);
void PutRewardNormalizer(const std::optional<RewardNormalizer>& n, util::ByteWriter& out);
void GetRewardNormalizer(util::ByteReader& in, std::optional<RewardNormalizer>* n);
void PutObsNormalizer(const std::optional<ObservationNormalizer>& n, util::ByteWriter& out);
void GetObsNormalizer(util::ByteReader& in, std::optional<ObservationNormalizer>* n);
void PutCurve(const std::vector<TrainProgress>& curve, util::ByteWriter& out);
std::vector<TrainProgress> GetCurve(util::ByteReader& in);
void PutEvals(const std::vector<CheckpointEval>& evals, util::ByteWriter& out);
std::vector<CheckpointEval> GetEvals(util::ByteReader& in);

// The per-environment and last-100-episodes bookkeeping both trainers keep.
struct EpisodeBook {
  std::vector<double> episode_return;  // running, per environment
  std::vector<int> episode_length;
  std::deque<double> recent_returns;  // the last 100 ended episodes
  std::deque<int> recent_lengths;
  int episodes = 0;
};
void PutEpisodes(const EpisodeBook& book, util::ByteWriter& out);
// `book` keeps its number of environments; a different stored one fails the reader.
void GetEpisodes(util::ByteReader& in, EpisodeBook* book);

}  // namespace xrl::rl

#endif  // XRL_CORE_RL_TRAIN_CHECKPOINT_H_
