#include "core/rl/train_checkpoint.h"

#include <cstdint>

#include "absl/strings/str_cat.h"

namespace xrl::rl {
namespace {

constexpr std::string_view kMagic = "xrl.train_checkpoint.v1";

std::vector<double> ToDoubles(const std::deque<double>& d) { return {d.begin(), d.end()}; }

template <typename Container>
std::vector<int64_t> ToInt64s(const Container& c) {
  return std::vector<int64_t>(c.begin(), c.end());
}

}  // namespace

void PutHeader(std::string_view kind, std::string_view config_json, util::ByteWriter& out) {
  out.Bytes(kMagic);
  out.Bytes(kind);
  out.Bytes(config_json);
}

absl::Status CheckHeader(std::string_view kind, std::string_view config_json,
                         util::ByteReader& in) {
  const std::string magic = in.Bytes();
  if (in.ok() && magic != kMagic) in.Fail("not an xrl training checkpoint");
  const std::string stored_kind = in.Bytes();
  const std::string stored_config = in.Bytes();
  if (absl::Status s = in.status(); !s.ok()) return s;
  if (stored_kind != kind) {
    return absl::FailedPreconditionError(
        absl::StrCat("the checkpoint is of a ", stored_kind, " trainer, not ", std::string(kind)));
  }
  if (stored_config != config_json) {
    return absl::FailedPreconditionError("the checkpoint is of another configuration");
  }
  return absl::OkStatus();
}

void PutParams(const Eigen::VectorXf& params, util::ByteWriter& out) {
  out.F32s({params.data(), static_cast<size_t>(params.size())});
}

void GetParams(util::ByteReader& in, Eigen::VectorXf* params) {
  std::vector<float> v = in.F32s();
  if (!in.ok()) return;
  if (static_cast<int64_t>(v.size()) != params->size()) {
    in.Fail(absl::StrCat(v.size(), " parameters where ", params->size(), " were expected"));
    return;
  }
  *params = Eigen::Map<const Eigen::VectorXf>(v.data(), params->size());
}

void PutAdam(const nn::Adam& adam, util::ByteWriter& out) {
  out.I64(adam.steps());
  PutParams(adam.first_moment(), out);
  PutParams(adam.second_moment(), out);
}

void GetAdam(util::ByteReader& in, nn::Adam* adam) {
  const int64_t steps = in.I64();
  Eigen::VectorXf m = adam->first_moment(), v = adam->second_moment();
  GetParams(in, &m);
  GetParams(in, &v);
  if (!in.ok()) return;
  if (steps < 0 || steps > INT32_MAX || !adam->Restore(static_cast<int>(steps), m, v)) {
    in.Fail("bad optimiser state");
  }
}

void PutStats(const RunningMeanStd& stats, util::ByteWriter& out) {
  out.F64s(stats.mean());
  out.F64s(stats.var());
  out.F64(stats.count());
}

void GetStats(util::ByteReader& in, RunningMeanStd* stats) {
  std::vector<double> mean = in.F64s();
  std::vector<double> var = in.F64s();
  const double count = in.F64();
  if (!in.ok()) return;
  if (static_cast<int>(mean.size()) != stats->dim()) {
    in.Fail(absl::StrCat("statistics of dimension ", mean.size(), " where ", stats->dim(),
                         " was expected"));
    return;
  }
  if (absl::Status s = stats->Set(std::move(mean), std::move(var), count); !s.ok()) {
    in.Fail(s.message());
  }
}

void PutObsNormalizer(const std::optional<ObservationNormalizer>& n, util::ByteWriter& out) {
  out.U8(n.has_value() ? 1 : 0);
  if (n.has_value()) PutStats(n->stats(), out);
}

void GetObsNormalizer(util::ByteReader& in, std::optional<ObservationNormalizer>* n) {
  const bool present = in.U8() != 0;
  if (!in.ok()) return;
  if (present != n->has_value()) {
    in.Fail("observation normaliser present in one of checkpoint and configuration only");
    return;
  }
  if (present) GetStats(in, &(*n)->mutable_stats());
}

void PutRewardNormalizer(const std::optional<RewardNormalizer>& n, util::ByteWriter& out) {
  out.U8(n.has_value() ? 1 : 0);
  if (!n.has_value()) return;
  PutStats(n->stats(), out);
  out.F64s(n->returns());
}

void GetRewardNormalizer(util::ByteReader& in, std::optional<RewardNormalizer>* n) {
  const bool present = in.U8() != 0;
  if (!in.ok()) return;
  if (present != n->has_value()) {
    in.Fail("reward normaliser present in one of checkpoint and configuration only");
    return;
  }
  if (!present) return;
  RunningMeanStd stats(1);
  GetStats(in, &stats);
  std::vector<double> returns = in.F64s();
  if (!in.ok()) return;
  if (absl::Status s = (*n)->Restore(std::move(stats), std::move(returns)); !s.ok()) {
    in.Fail(s.message());
  }
}

void PutCurve(const std::vector<TrainProgress>& curve, util::ByteWriter& out) {
  out.U64(curve.size());
  for (const TrainProgress& p : curve) {
    out.I64(p.iteration);
    out.I64(p.timesteps);
    out.I64(p.total_timesteps);
    out.I64(p.episodes);
    for (double v :
         {p.mean_return, p.mean_length, p.policy_loss, p.value_loss, p.entropy, p.approx_kl,
          p.clip_fraction, p.learning_rate, p.clip_range, p.steps_per_second}) {
      out.F64(v);
    }
  }
}

std::vector<TrainProgress> GetCurve(util::ByteReader& in) {
  std::vector<TrainProgress> curve;
  const uint64_t n = in.U64();
  for (uint64_t i = 0; i < n && in.ok(); ++i) {
    TrainProgress p;
    p.iteration = static_cast<int>(in.I64());
    p.timesteps = in.I64();
    p.total_timesteps = in.I64();
    p.episodes = static_cast<int>(in.I64());
    for (double* v :
         {&p.mean_return, &p.mean_length, &p.policy_loss, &p.value_loss, &p.entropy, &p.approx_kl,
          &p.clip_fraction, &p.learning_rate, &p.clip_range, &p.steps_per_second}) {
      *v = in.F64();
    }
    curve.push_back(p);
  }
  return curve;
}

void PutEvals(const std::vector<CheckpointEval>& evals, util::ByteWriter& out) {
  out.U64(evals.size());
  for (const CheckpointEval& e : evals) {
    out.I64(e.timesteps);
    out.F64(e.mean_return);
  }
}

std::vector<CheckpointEval> GetEvals(util::ByteReader& in) {
  std::vector<CheckpointEval> evals;
  const uint64_t n = in.U64();
  for (uint64_t i = 0; i < n && in.ok(); ++i) {
    CheckpointEval e;
    e.timesteps = in.I64();
    e.mean_return = in.F64();
    evals.push_back(e);
  }
  return evals;
}

void PutEpisodes(const EpisodeBook& book, util::ByteWriter& out) {
  out.F64s(book.episode_return);
  out.I64s(ToInt64s(book.episode_length));
  out.F64s(ToDoubles(book.recent_returns));
  out.I64s(ToInt64s(book.recent_lengths));
  out.I64(book.episodes);
}

void GetEpisodes(util::ByteReader& in, EpisodeBook* book) {
  std::vector<double> returns = in.F64s();
  std::vector<int64_t> lengths = in.I64s();
  std::vector<double> recent_returns = in.F64s();
  std::vector<int64_t> recent_lengths = in.I64s();
  const int64_t episodes = in.I64();
  if (!in.ok()) return;
  if (returns.size() != book->episode_return.size() || lengths.size() != returns.size() ||
      recent_returns.size() != recent_lengths.size() || recent_returns.size() > 100 ||
      episodes < 0 || episodes > INT32_MAX) {
    in.Fail("inconsistent episode bookkeeping");
    return;
  }
  book->episode_return = std::move(returns);
  book->episode_length.assign(lengths.begin(), lengths.end());
  book->recent_returns.assign(recent_returns.begin(), recent_returns.end());
  book->recent_lengths.assign(recent_lengths.begin(), recent_lengths.end());
  book->episodes = static_cast<int>(episodes);
}

}  // namespace xrl::rl
