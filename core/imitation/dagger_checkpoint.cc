#include "core/imitation/dagger_checkpoint.h"

#include <cmath>

#include "absl/strings/str_cat.h"
#include "core/rl/train_checkpoint.h"
#include "core/util/byte_codec.h"

namespace xrl::imitation {
namespace {

void PutPosition(const DaggerPosition& p, util::ByteWriter& out) {
  out.I64(p.rounds_done);
  for (uint64_t word : p.coins) out.U64(word);
  out.F64s(p.env.state);
  for (uint64_t word : p.env.rng) out.U64(word);
  out.I64(p.env.elapsed_steps);
  out.I64(p.env.max_episode_steps);
  out.U8(p.env.already_terminated ? 1 : 0);
  out.F32s(p.obs);
  out.U64(p.episode);
  out.F64(p.best_return);
  out.I64(p.best_iteration);
}

void GetPosition(util::ByteReader& in, DaggerPosition* p) {
  p->rounds_done = static_cast<int>(in.I64());
  for (uint64_t& word : p->coins) word = in.U64();
  p->env.state = in.F64s();
  for (uint64_t& word : p->env.rng) word = in.U64();
  p->env.elapsed_steps = static_cast<int>(in.I64());
  p->env.max_episode_steps = static_cast<int>(in.I64());
  p->env.already_terminated = in.U8() != 0;
  p->obs = in.F32s();
  p->episode = in.U64();
  p->best_return = in.F64();
  p->best_iteration = static_cast<int>(in.I64());
}

std::vector<int64_t> Int64s(const std::vector<int>& v) { return {v.begin(), v.end()}; }

std::vector<int> Ints(const std::vector<int64_t>& v) { return {v.begin(), v.end()}; }

// Invariant: the field order is the format's (kept since the first resumable DAgger).
template <rl::ActionSpace Space>
void PutRound(DaggerRoundOf<Space> r, util::ByteWriter& out) {
  out.I64(r.iteration);
  out.I64(r.rows);
  for (double v : {r.beta, r.teacher_share, r.eval_mean_return, r.eval_std_return, TrainFigure(r),
                   r.mean_weight}) {
    out.F64(v);
  }
}

template <rl::ActionSpace Space>
DaggerRoundOf<Space> GetRound(util::ByteReader& in) {
  DaggerRoundOf<Space> r;
  r.iteration = static_cast<int>(in.I64());
  r.rows = static_cast<int>(in.I64());
  for (double* v : {&r.beta, &r.teacher_share, &r.eval_mean_return, &r.eval_std_return,
                    &TrainFigure(r), &r.mean_weight}) {
    *v = in.F64();
  }
  return r;
}

}  // namespace

std::span<const double> FitWeights(std::span<const double> weights) {
  double sum = 0.0;
  for (double w : weights) sum += w;
  // No state where the action matters yet: fit unweighted rather than on nothing.
  if (!(sum > 0.0)) return {};
  return weights;
}

template <rl::ActionSpace Space>
std::string SaveDagger(std::string_view config, const DaggerPosition& p,
                       const eval::DatasetOf<Space>& d, const std::vector<double>& weights,
                       const std::vector<DaggerRoundOf<Space>>& rounds) {
  util::ByteWriter out;
  rl::PutHeader(eval::ActionKind<Space>::kDaggerKind, config, out);
  PutPosition(p, out);
  out.F32s(d.obs);
  if constexpr (Space::kContinuous) {
    out.F32s(d.actions);
  } else {
    out.I64s(Int64s(d.actions));
  }
  out.I64s(Int64s(d.episode_ids));
  out.F64s(weights);
  out.U64(rounds.size());
  for (const DaggerRoundOf<Space>& r : rounds) PutRound<Space>(r, out);
  return out.Take();
}

template <rl::ActionSpace Space>
absl::Status LoadDagger(std::string_view config, std::string_view bytes, DaggerPosition* p,
                        eval::DatasetOf<Space>* d, std::vector<double>* weights,
                        std::vector<DaggerRoundOf<Space>>* rounds) {
  util::ByteReader in(bytes, "DAgger checkpoint");
  if (absl::Status s = rl::CheckHeader(eval::ActionKind<Space>::kDaggerKind, config, in); !s.ok()) {
    return s;
  }
  GetPosition(in, p);
  d->obs = in.F32s();
  if constexpr (Space::kContinuous) {
    d->actions = in.F32s();
  } else {
    d->actions = Ints(in.I64s());
  }
  d->episode_ids = Ints(in.I64s());
  *weights = in.F64s();
  const uint64_t n = in.U64();
  rounds->clear();
  for (uint64_t i = 0; i < n && in.ok(); ++i) rounds->push_back(GetRound<Space>(in));
  if (absl::Status s = in.status(/*require_end=*/true); !s.ok()) return s;
  const int rows = d->size();
  const bool consistent =
      d->obs_dim > 0 && d->obs.size() == static_cast<size_t>(rows) * d->obs_dim &&
      d->episode_ids.size() == static_cast<size_t>(rows) &&
      (weights->empty() || weights->size() == static_cast<size_t>(rows)) && p->rounds_done >= 1 &&
      rounds->size() == static_cast<size_t>(p->rounds_done) && rounds->back().rows == rows &&
      p->best_iteration >= 0 && p->best_iteration < p->rounds_done &&
      p->obs.size() == static_cast<size_t>(d->obs_dim);
  if (!consistent) return absl::DataLossError("DAgger checkpoint: inconsistent sizes");
  return absl::OkStatus();
}

template <rl::ActionSpace Space>
eval::DatasetOf<Space> Prefix(const eval::DatasetOf<Space>& d, int rows) {
  eval::DatasetOf<Space> out = d;
  out.obs.resize(static_cast<size_t>(rows) * d.obs_dim);
  if constexpr (Space::kContinuous) {
    out.actions.resize(static_cast<size_t>(rows) * d.action_dim);
  } else {
    out.actions.resize(rows);
    if (!out.probs.empty()) out.probs.resize(static_cast<size_t>(rows) * d.num_actions);
  }
  if (!out.episode_ids.empty()) out.episode_ids.resize(rows);
  if (!out.values.empty()) out.values.resize(rows);
  return out;
}

template std::string SaveDagger<rl::Discrete>(std::string_view, const DaggerPosition&,
                                              const data::Dataset&, const std::vector<double>&,
                                              const std::vector<DaggerRound>&);
template std::string SaveDagger<rl::Box>(std::string_view, const DaggerPosition&,
                                         const data::ContinuousDataset&, const std::vector<double>&,
                                         const std::vector<ContinuousDaggerRound>&);
template absl::Status LoadDagger<rl::Discrete>(std::string_view, std::string_view, DaggerPosition*,
                                               data::Dataset*, std::vector<double>*,
                                               std::vector<DaggerRound>*);
template absl::Status LoadDagger<rl::Box>(std::string_view, std::string_view, DaggerPosition*,
                                          data::ContinuousDataset*, std::vector<double>*,
                                          std::vector<ContinuousDaggerRound>*);
template data::Dataset Prefix<rl::Discrete>(const data::Dataset&, int);
template data::ContinuousDataset Prefix<rl::Box>(const data::ContinuousDataset&, int);

}  // namespace xrl::imitation
