// Fixed figures the report compares itself with: the paper's figure numbers per environment, and
// the mean returns and wall times of the reference pipeline (the same pipeline built from
// Stable-Baselines3 and scikit-learn on a 2-core machine; kReferenceDescription says which).
#ifndef XRL_CORE_REPORT_PAPER_REFERENCE_H_
#define XRL_CORE_REPORT_PAPER_REFERENCE_H_

#include <array>
#include <optional>
#include <string_view>

namespace xrl::report {

// The paper's agents, in the column order of ReferenceRun::returns.
inline constexpr std::array<const char*, 6> kPaperAgents = {"teacher", "tree-d1", "tree-d2",
                                                            "tree-d3", "tree-d4", "logreg"};

// What the reference figures are, for the page: "the reference pipeline ... (bench/RESULTS.md)".
inline constexpr char kReferenceDescription[] =
    "the reference pipeline: the same steps (a PPO teacher with the RL Baselines3 Zoo "
    "hyperparameters, a 10,000-step dataset, behaviour-cloned trees of depth 1 to 4 and a "
    "logistic regression, each evaluated over a hundred episodes) built from Stable-Baselines3 "
    "and scikit-learn 1.2.1, run on a 2-vCPU AMD EPYC (2.1 GHz) Debian 12 machine, the kind xrl's "
    "benchmarks use (bench/RESULTS.md, \"The pipeline through the server\")";
// Students the reference pipeline fitted per environment: trees of depth 1-4 and a logistic
// regression, all by behaviour cloning.
inline constexpr int kReferenceStudentsPerEnv = 5;

// The reference pipeline's results on one environment.
struct ReferenceRun {
  const char* env_id;
  double seconds;  // wall time of the whole reference pipeline on this environment
  // Mean return of each of kPaperAgents, in that order (environment reward units).
  std::array<double, kPaperAgents.size()> returns;
};

// The reference run of `env_id`, or nullptr when there is none. The result lives for the program.
const ReferenceRun* FindReferenceRun(std::string_view env_id);

// The paper's three figures per environment; the values are offsets from the first one.
enum class PaperFigure { kReturns = 0, kImportances = 1, kTree = 2 };

// The number the paper gives that figure for `env_id` ("Figure 3"), or nullopt when the paper
// does not cover the environment.
std::optional<int> PaperFigureNumber(std::string_view env_id, PaperFigure figure);

}  // namespace xrl::report

#endif  // XRL_CORE_REPORT_PAPER_REFERENCE_H_
