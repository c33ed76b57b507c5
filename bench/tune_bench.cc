// Return-tuned trees end to end in core/ (no server). For each environment and seed: trains the
// PPO teacher with xrl's preset, collects 10,000 steps (episode k reset with seed 20000 + k),
// fits the behaviour-cloning tree of the environment's depth and the DAgger tree (default
// options: selection episodes 50000 + j; with --viper 1 also the VIPER tree), takes the one with
// the higher mean return on the search set (200 episodes, seeds 70000 + i) as the imitation
// start, tunes from the best of the starts as a distill job does (core/tune/best_start.h: for
// MountainCar-v0 depth 2 also the exhaustive grid's best) and evaluates the imitation start and
// the result over 100 episodes reset with seeds 10000 + i. Prints one Markdown row each.
// Then, for MountainCar-v0, the exhaustive depth-2 search (core/tune/exhaustive_depth2.h) on the
// same search set, its best trees evaluated on the evaluation seeds, the same trees after tuning
// from them, and the grid's best tuned with each of the seeds as the tuning seed.
// Usage: tune_bench [--env ID|all] [--seeds 0,1,2] [--budget N] [--round-digits K]
//        [--split-features 0|1] [--sigma S] [--grid T (0: no exhaustive search)] [--keep K]
//        [--bound-cells N]
//        [--exhaustive-only 0|1] [--print-trees 0|1 (to stderr)] [--viper 0|1 (a VIPER start
//        too)] [--search-episodes N] [--exhaustive-grid T (the tune's second start; 0: off)]
#include <chrono>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "absl/strings/numbers.h"
#include "absl/strings/str_split.h"
#include "core/data/collector.h"
#include "core/eval/evaluate.h"
#include "core/explain/tree_export.h"
#include "core/imitation/dagger.h"
#include "core/rl/ppo_trainer.h"
#include "core/students/cart.h"
#include "core/tune/best_start.h"
#include "core/tune/exhaustive_depth2.h"
#include "core/tune/return_evaluator.h"
#include "core/tune/tune_tree.h"

namespace {

struct Task {
  std::string env;
  int depth;
};

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

double SearchReturn(const xrl::students::DecisionTree& tree, const xrl::tune::TuneOptions& o) {
  auto evaluator =
      xrl::tune::ReturnEvaluator::Create(tree.env_id(), o.search_episodes, o.search_seed);
  return evaluator->MeanReturn(xrl::tune::CompactTree::From(tree));
}

double EvalReturn(const xrl::rl::Policy& policy) {
  return xrl::eval::Evaluate(policy, {100, 10000})->mean;
}

// The teacher, its imitation trees and the tuned tree for one environment and seed.
int RunTask(const Task& task, uint64_t seed, const xrl::tune::TuneOptions& options, bool with_viper,
            bool print_trees) {
  const auto start_clock = std::chrono::steady_clock::now();
  xrl::rl::PpoConfig config = *xrl::rl::PpoPreset(task.env);
  config.seed = seed;
  auto trained = xrl::rl::TrainPpo(config);
  if (!trained.ok()) {
    std::fprintf(stderr, "%s\n", trained.status().ToString().c_str());
    return 1;
  }
  const xrl::rl::PpoTeacher& teacher = trained->teacher;
  const xrl::data::Dataset data = *xrl::data::Collect(teacher, {10000, 20000});
  xrl::students::CartOptions cart;
  cart.max_depth = task.depth;
  const xrl::students::DecisionTree bc = *xrl::students::FitCart(data, cart);
  const xrl::imitation::StudentFitter<xrl::students::DecisionTree> fit =
      [&](const xrl::data::Dataset& d, std::span<const double> w) {
        return xrl::students::FitCart(d, cart, w);
      };
  xrl::imitation::DaggerOptions dagger_options;
  dagger_options.q.gamma = teacher.config().gamma;
  auto dagger = xrl::imitation::RunDagger(teacher, fit, dagger_options);
  if (!dagger.ok()) {
    std::fprintf(stderr, "%s\n", dagger.status().ToString().c_str());
    return 1;
  }
  // The imitation start: the best on the search set of bc, DAgger and (with --viper 1) VIPER.
  std::vector<std::pair<const char*, xrl::students::DecisionTree>> imitation = {
      {"bc", bc}, {"dagger", *dagger->best}};
  if (with_viper) {
    dagger_options.viper = true;
    auto viper = xrl::imitation::RunDagger(teacher, fit, dagger_options);
    if (!viper.ok()) {
      std::fprintf(stderr, "%s\n", viper.status().ToString().c_str());
      return 1;
    }
    imitation.emplace_back("viper", *viper->best);
  }
  size_t chosen = 0;
  double chosen_search = SearchReturn(imitation[0].second, options);
  for (size_t i = 1; i < imitation.size(); ++i) {
    const double v = SearchReturn(imitation[i].second, options);
    if (v > chosen_search) {
      chosen = i;
      chosen_search = v;
    }
  }
  const xrl::students::DecisionTree& start = imitation[chosen].second;
  const double setup_s = Seconds(start_clock);

  // As the distill job does: the best of the starts (core/tune/best_start.h).
  auto best = xrl::tune::TuneFromBestStart(start, task.depth, options);
  if (!best.ok()) {
    std::fprintf(stderr, "%s\n", best.status().ToString().c_str());
    return 1;
  }
  const xrl::tune::TuneResult* tuned = &best->tuned;
  const double start_eval = EvalReturn(start);
  const double tuned_eval = EvalReturn(*tuned->tree);
  std::printf(
      "| %s d%d | %llu | %.1f | %s %.2f | %.1f | %s | %.2f | %.2f | %.1f | %+.2f | %lld | %.1f | "
      "%.1f | %s |\n",
      task.env.c_str(), task.depth, static_cast<unsigned long long>(seed), EvalReturn(teacher),
      imitation[chosen].first, chosen_search, start_eval,
      std::string(xrl::tune::StartKindName(best->start)).c_str(), tuned->start_search_return,
      tuned->search_return, tuned_eval, tuned->search_return - tuned_eval,
      static_cast<long long>(tuned->evaluations), best->wall_seconds, setup_s,
      tuned->rounded ? "yes" : "no");
  for (const xrl::tune::StartOutcome& o : best->starts) {
    std::fprintf(stderr, "  start %s: %.2f -> %.2f on the search set, %lld evaluations, %.1f s\n",
                 std::string(xrl::tune::StartKindName(o.kind)).c_str(), o.start_search_return,
                 o.search_return, static_cast<long long>(o.evaluations), o.seconds);
  }
  if (print_trees) {
    std::fprintf(stderr, "%s seed %llu start:\n%s\ntuned:\n%s\n", task.env.c_str(),
                 static_cast<unsigned long long>(seed),
                 xrl::explain::TreeRulesText(start, 4).c_str(),
                 xrl::explain::TreeRulesText(*tuned->tree, 4).c_str());
  }
  std::fflush(stdout);
  return 0;
}

int RunExhaustive(int grid, int keep, int bound_cells, const xrl::tune::TuneOptions& options,
                  const std::vector<uint64_t>& tune_seeds) {
  xrl::tune::ExhaustiveDepth2Options ex;
  ex.env_id = "MountainCar-v0";
  ex.search_episodes = options.search_episodes;
  ex.search_seed = options.search_seed;
  ex.grid_size = grid;
  ex.keep = keep;
  ex.bound_cells = bound_cells;
  std::fprintf(stderr, "exhaustive depth-2 search, grid %d per feature\n", grid);
  auto r = xrl::tune::ExhaustiveDepth2(ex, nullptr, [](const xrl::tune::ExhaustiveProgress& p) {
    std::fprintf(stderr, "  roots %d/%d, trees %lld, best %.3f\n", p.roots_done, p.roots,
                 static_cast<long long>(p.trees), p.best_search_return);
  });
  if (!r.ok()) {
    std::fprintf(stderr, "%s\n", r.status().ToString().c_str());
    return 1;
  }
  std::printf(
      "\nMountainCar-v0 exhaustive depth-2 search: grid %d per feature, %lld trees (%lld skipped "
      "as duplicates, %lld stopped by the bound), %lld env steps, %.1f s; no policy at all can "
      "score above %.2f on this search set (the proven bound)\n\n",
      grid, static_cast<long long>(r->trees), static_cast<long long>(r->duplicates),
      static_cast<long long>(r->pruned), static_cast<long long>(r->steps), r->wall_seconds,
      r->return_bound);
  std::printf(
      "| rank | tree (x = position, v = velocity; actions 0 left, 1 none, 2 right) | search return "
      "| eval return | tuned search | tuned eval | tune s |\n");
  std::printf("|---|---|---|---|---|---|---|\n");
  const char* names[] = {"x", "v"};
  int rank = 0;
  std::optional<xrl::students::DecisionTree> best_grid_tree;
  for (const xrl::tune::ScoredTree& s : r->best) {
    ++rank;
    std::string text;
    for (size_t i = 0; i < s.tree.nodes.size(); ++i) {
      const xrl::tune::CompactNode& n = s.tree.nodes[i];
      char buf[96];
      if (n.feature >= 0) {
        std::snprintf(buf, sizeof buf, "%zu: %s <= %.4g ? %d : %d; ", i, names[n.feature],
                      n.threshold, n.left, n.right);
      } else {
        std::snprintf(buf, sizeof buf, "%zu: a%d; ", i, n.action);
      }
      text += buf;
    }
    const xrl::students::DecisionTree tree = s.tree.ToDecisionTree("MountainCar-v0", 2, 3);
    auto tuned = xrl::tune::TuneTree(tree, options);
    if (!tuned.ok()) {
      std::fprintf(stderr, "%s\n", tuned.status().ToString().c_str());
      return 1;
    }
    std::printf("| %d | %s | %.2f | %.2f | %.2f | %.2f | %.1f |\n", rank, text.c_str(),
                s.search_return, EvalReturn(tree), tuned->search_return, EvalReturn(*tuned->tree),
                tuned->wall_seconds);
    std::fflush(stdout);
    if (rank == 1) best_grid_tree = tree;
  }
  // The grid's best, tuned with three tuning seeds: the rows for the depth-2 target.
  std::printf(
      "\n| start | tune seed | start search | start eval | tuned search | tuned eval | gap | "
      "evaluations | tune s | rounded |\n|---|---|---|---|---|---|---|---|---|---|\n");
  for (uint64_t seed : tune_seeds) {
    xrl::tune::TuneOptions o = options;
    o.seed = seed;
    auto tuned = xrl::tune::TuneTree(*best_grid_tree, o);
    if (!tuned.ok()) return 1;
    const double eval = EvalReturn(*tuned->tree);
    std::printf("| grid best | %llu | %.2f | %.1f | %.2f | %.1f | %+.2f | %lld | %.1f | %s |\n",
                static_cast<unsigned long long>(seed), tuned->start_search_return,
                EvalReturn(*best_grid_tree), tuned->search_return, eval,
                tuned->search_return - eval, static_cast<long long>(tuned->evaluations),
                tuned->wall_seconds, tuned->rounded ? "yes" : "no");
    std::printf("\n```\n%s```\n\n", xrl::explain::TreeRulesText(*tuned->tree, 4).c_str());
    std::fflush(stdout);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<Task> tasks = {{"CartPole-v1", 2}, {"MountainCar-v0", 2}, {"Acrobot-v1", 3}};
  std::vector<uint64_t> seeds = {0, 1, 2};
  xrl::tune::TuneOptions options;
  int grid = 16, keep = 5, bound_cells = 1500;
  bool exhaustive_only = false, print_trees = false, with_viper = false;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string flag = argv[i], value = argv[i + 1];
    if (flag == "--env" && value != "all") {
      std::erase_if(tasks, [&](const Task& t) { return t.env != value; });
    }
    if (flag == "--seeds") {
      seeds.clear();
      for (absl::string_view s : absl::StrSplit(value, ',')) {
        uint64_t v = 0;
        if (absl::SimpleAtoi(s, &v)) seeds.push_back(v);
      }
    }
    if (flag == "--budget") options.budget = std::stoll(value);
    if (flag == "--round-digits") options.round_digits = std::stoi(value);
    if (flag == "--split-features") options.tune_split_features = value == "1";
    if (flag == "--sigma") options.initial_sigma = std::stod(value);
    if (flag == "--grid") grid = std::stoi(value);
    if (flag == "--keep") keep = std::stoi(value);
    if (flag == "--bound-cells") bound_cells = std::stoi(value);
    if (flag == "--exhaustive-only") exhaustive_only = value == "1";
    if (flag == "--print-trees") print_trees = value == "1";
    if (flag == "--viper") with_viper = value == "1";
    if (flag == "--search-episodes") options.search_episodes = std::stoi(value);
    if (flag == "--exhaustive-grid") options.exhaustive_grid = std::stoi(value);
  }
  if (absl::Status s = options.Validate(); !s.ok()) {
    std::fprintf(stderr, "%s\n", s.ToString().c_str());
    return 2;
  }
  const auto clock = std::chrono::steady_clock::now();
  if (!exhaustive_only) {
    std::printf(
        "tune: budget %lld, search set %d episodes (seeds %llu + i), initial sigma %g, leaf "
        "actions %s, split features %s, round digits %d, exhaustive grid %d\n\n",
        static_cast<long long>(options.budget), options.search_episodes,
        static_cast<unsigned long long>(options.search_seed), options.initial_sigma,
        options.tune_leaf_actions ? "on" : "off", options.tune_split_features ? "on" : "off",
        options.round_digits, options.exhaustive_grid);
    std::printf(
        "| env | seed | teacher eval | imitation start (search) | its eval | winning start | its "
        "search | tuned search | tuned eval | gap (search - eval) | evaluations | tune s (all "
        "starts) | teacher + imitation s | rounded |\n");
    std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    for (const Task& task : tasks) {
      for (uint64_t seed : seeds) {
        if (RunTask(task, seed, options, with_viper, print_trees) != 0) return 1;
      }
    }
  }
  if (grid > 0 && (exhaustive_only || std::any_of(tasks.begin(), tasks.end(), [](const Task& t) {
                     return t.env == "MountainCar-v0";
                   }))) {
    if (RunExhaustive(grid, keep, bound_cells, options, seeds) != 0) return 1;
  }
  std::printf("\ntotal %.1f s\n", Seconds(clock));
  return 0;
}
