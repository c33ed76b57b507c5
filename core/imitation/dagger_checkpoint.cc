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

// The figures both kinds of round share, then the kind's own (train accuracy or R^2).
void PutRoundCommon(int iteration, double beta, int rows, double teacher_share, double mean,
                    double std, double train, double mean_weight, util::ByteWriter& out) {
  out.I64(iteration);
  out.I64(rows);
  for (double v : {beta, teacher_share, mean, std, train, mean_weight}) out.F64(v);
}

template <typename Round, typename Train>
Round GetRoundCommon(util::ByteReader& in, Train Round::*train) {
  Round r;
  r.iteration = static_cast<int>(in.I64());
  r.rows = static_cast<int>(in.I64());
  for (double* v : {&r.beta, &r.teacher_share, &r.eval_mean_return, &r.eval_std_return, &(r.*train),
                    &r.mean_weight}) {
    *v = in.F64();
  }
  return r;
}

std::vector<int64_t> Int64s(const std::vector<int>& v) { return {v.begin(), v.end()}; }

std::vector<int> Ints(const std::vector<int64_t>& v) { return {v.begin(), v.end()}; }

template <typename Dataset, typename Round, typename PutActions, typename PutRound>
std::string Save(std::string_view kind, std::string_view config, const DaggerPosition& p,
                 const Dataset& d, const std::vector<double>& weights,
                 const std::vector<Round>& rounds, const PutActions& put_actions,
                 const PutRound& put_round) {
  util::ByteWriter out;
  rl::PutHeader(kind, config, out);
  PutPosition(p, out);
  out.F32s(d.obs);
  put_actions(d, out);
  out.I64s(Int64s(d.episode_ids));
  out.F64s(weights);
  out.U64(rounds.size());
  for (const Round& r : rounds) put_round(r, out);
  return out.Take();
}

template <typename Dataset, typename Round, typename GetActions, typename GetRound>
absl::Status Load(std::string_view kind, std::string_view config, std::string_view bytes,
                  DaggerPosition* p, Dataset* d, std::vector<double>* weights,
                  std::vector<Round>* rounds, const GetActions& get_actions,
                  const GetRound& get_round) {
  util::ByteReader in(bytes, "DAgger checkpoint");
  if (absl::Status s = rl::CheckHeader(kind, config, in); !s.ok()) return s;
  GetPosition(in, p);
  d->obs = in.F32s();
  get_actions(in, d);
  d->episode_ids = Ints(in.I64s());
  *weights = in.F64s();
  const uint64_t n = in.U64();
  rounds->clear();
  for (uint64_t i = 0; i < n && in.ok(); ++i) rounds->push_back(get_round(in));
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

}  // namespace

std::span<const double> FitWeights(std::span<const double> weights) {
  double sum = 0.0;
  for (double w : weights) sum += w;
  // No state where the action matters yet: fit unweighted rather than on nothing.
  if (!(sum > 0.0)) return {};
  return weights;
}

std::string SaveDagger(std::string_view kind, std::string_view config, const DaggerPosition& p,
                       const data::Dataset& d, const std::vector<double>& weights,
                       const std::vector<DaggerRound>& rounds) {
  return Save(
      kind, config, p, d, weights, rounds,
      [](const data::Dataset& data, util::ByteWriter& out) { out.I64s(Int64s(data.actions)); },
      [](const DaggerRound& r, util::ByteWriter& out) {
        PutRoundCommon(r.iteration, r.beta, r.rows, r.teacher_share, r.eval_mean_return,
                       r.eval_std_return, r.train_accuracy, r.mean_weight, out);
      });
}

absl::Status LoadDagger(std::string_view kind, std::string_view config, std::string_view bytes,
                        DaggerPosition* p, data::Dataset* d, std::vector<double>* weights,
                        std::vector<DaggerRound>* rounds) {
  return Load(
      kind, config, bytes, p, d, weights, rounds,
      [](util::ByteReader& in, data::Dataset* data) { data->actions = Ints(in.I64s()); },
      [](util::ByteReader& in) { return GetRoundCommon(in, &DaggerRound::train_accuracy); });
}

std::string SaveDagger(std::string_view kind, std::string_view config, const DaggerPosition& p,
                       const data::ContinuousDataset& d, const std::vector<double>& weights,
                       const std::vector<ContinuousDaggerRound>& rounds) {
  return Save(
      kind, config, p, d, weights, rounds,
      [](const data::ContinuousDataset& data, util::ByteWriter& out) { out.F32s(data.actions); },
      [](const ContinuousDaggerRound& r, util::ByteWriter& out) {
        PutRoundCommon(r.iteration, r.beta, r.rows, r.teacher_share, r.eval_mean_return,
                       r.eval_std_return, r.train_r_squared, r.mean_weight, out);
      });
}

absl::Status LoadDagger(std::string_view kind, std::string_view config, std::string_view bytes,
                        DaggerPosition* p, data::ContinuousDataset* d, std::vector<double>* weights,
                        std::vector<ContinuousDaggerRound>* rounds) {
  return Load(
      kind, config, bytes, p, d, weights, rounds,
      [](util::ByteReader& in, data::ContinuousDataset* data) { data->actions = in.F32s(); },
      [](util::ByteReader& in) {
        return GetRoundCommon(in, &ContinuousDaggerRound::train_r_squared);
      });
}

data::Dataset Prefix(const data::Dataset& d, int rows) {
  data::Dataset out = d;
  out.obs.resize(static_cast<size_t>(rows) * d.obs_dim);
  out.actions.resize(rows);
  if (!out.episode_ids.empty()) out.episode_ids.resize(rows);
  if (!out.probs.empty()) out.probs.resize(static_cast<size_t>(rows) * d.num_actions);
  if (!out.values.empty()) out.values.resize(rows);
  return out;
}

data::ContinuousDataset Prefix(const data::ContinuousDataset& d, int rows) {
  data::ContinuousDataset out = d;
  out.obs.resize(static_cast<size_t>(rows) * d.obs_dim);
  out.actions.resize(static_cast<size_t>(rows) * d.action_dim);
  if (!out.episode_ids.empty()) out.episode_ids.resize(rows);
  if (!out.values.empty()) out.values.resize(rows);
  return out;
}

}  // namespace xrl::imitation
