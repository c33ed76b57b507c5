// Fixed figures the report compares itself with: the paper's figure numbers per environment, and
// the mean returns and wall times of the reference pipeline (the same pipeline built from
// Stable-Baselines3 and scikit-learn on a 2-core machine; the project's issue 6).
#ifndef XRL_CORE_REPORT_PAPER_REFERENCE_H_
#define XRL_CORE_REPORT_PAPER_REFERENCE_H_

#include <array>
#include <optional>
#include <string_view>

namespace xrl::report {

// The paper's agents, in the column order of ReferenceRun::returns.
inline constexpr std::array<const char*, 6> kPaperAgents = {"teacher", "tree-d1", "tree-d2",
                                                            "tree-d3", "tree-d4", "logreg"};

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
