// Which agents of an environment's results a figure or table shows, and over how many episodes
// they were evaluated. Pointers returned point into the EnvResults passed in.
#ifndef XRL_CORE_REPORT_AGENT_SELECTION_H_
#define XRL_CORE_REPORT_AGENT_SELECTION_H_

#include <string>
#include <vector>

#include "core/report/report_input.h"

namespace xrl::report {

// The paper's agents: the teacher and the behaviour-cloning students, in input order.
std::vector<const AgentResult*> PaperAgents(const EnvResults& e);

// The tree students of `method` ("bc", "dagger", "viper", "tune"), by max depth (stable).
std::vector<const AgentResult*> TreesOf(const EnvResults& e, const std::string& method);

// The methods of "bc", "dagger", "viper", "tune" (in that order) that have at least one tree.
std::vector<std::string> TreeMethods(const EnvResults& e);

// "bc" -> "behaviour cloning", "dagger" -> "DAgger", "viper" -> "VIPER", "tune" -> "return
// tuning"; others unchanged.
std::string MethodName(const std::string& method);

// The tree of any method (return-tuned trees included) with the fewest leaves (then the smaller
// max depth, then the first) whose mean return reaches `threshold`, or nullptr.
const AgentResult* SmallestSolving(const EnvResults& e, double threshold);

// The tree of max depth `depth` with the highest mean return (the first of equals), or nullptr.
const AgentResult* BestTreeOfDepth(const EnvResults& e, int depth);

// The behaviour-cloning tree agent of `tuned`'s max depth ("tree-d<k>"): what a return-tuned
// tree is compared with, as its starting point. nullptr when the pipeline fitted none.
const AgentResult* ImitationCounterpart(const EnvResults& e, const AgentResult& tuned);

// The fewest and most episodes any of a set of agents was evaluated over; {0, 0, 0} for none.
struct EpisodeRange {
  int fewest = 0;
  int most = 0;
  int agents = 0;  // how many agents the range covers

  bool uniform() const { return fewest == most; }
};
EpisodeRange EpisodesOf(const std::vector<const AgentResult*>& agents);
EpisodeRange EpisodesOf(const std::vector<AgentResult>& agents);

// "100 episodes"; when the agents differ, "3 to 100 episodes (the count differs by agent)".
std::string EpisodesText(const EpisodeRange& range);

}  // namespace xrl::report

#endif  // XRL_CORE_REPORT_AGENT_SELECTION_H_
