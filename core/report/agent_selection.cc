#include "core/report/agent_selection.h"

#include <algorithm>

#include "absl/strings/str_cat.h"

namespace xrl::report {

std::vector<const AgentResult*> PaperAgents(const EnvResults& e) {
  std::vector<const AgentResult*> paper;
  for (const AgentResult& a : e.agents) {
    if (a.method.empty() || a.method == "bc") paper.push_back(&a);
  }
  return paper;
}

std::vector<const AgentResult*> TreesOf(const EnvResults& e, const std::string& method) {
  std::vector<const AgentResult*> trees;
  for (const AgentResult& a : e.agents) {
    if (a.method == method && a.n_leaves > 0) trees.push_back(&a);
  }
  std::stable_sort(trees.begin(), trees.end(), [](const AgentResult* x, const AgentResult* y) {
    return x->max_depth < y->max_depth;
  });
  return trees;
}

std::vector<std::string> TreeMethods(const EnvResults& e) {
  std::vector<std::string> methods;
  for (const char* m : {"bc", "dagger", "viper", "tune"}) {
    if (!TreesOf(e, m).empty()) methods.push_back(m);
  }
  return methods;
}

std::string MethodName(const std::string& method) {
  if (method == "bc") return "behaviour cloning";
  if (method == "dagger") return "DAgger";
  if (method == "viper") return "VIPER";
  if (method == "tune") return "return tuning";
  return method;
}

const AgentResult* SmallestSolving(const EnvResults& e, double threshold) {
  const AgentResult* best = nullptr;
  for (const AgentResult& a : e.agents) {
    if (a.n_leaves == 0 || a.mean_return < threshold) continue;
    if (best == nullptr || a.n_leaves < best->n_leaves ||
        (a.n_leaves == best->n_leaves && a.max_depth < best->max_depth)) {
      best = &a;
    }
  }
  return best;
}

const AgentResult* BestTreeOfDepth(const EnvResults& e, int depth) {
  const AgentResult* best = nullptr;
  for (const AgentResult& a : e.agents) {
    if (a.n_leaves > 0 && a.max_depth == depth &&
        (best == nullptr || a.mean_return > best->mean_return)) {
      best = &a;
    }
  }
  return best;
}

const AgentResult* ImitationCounterpart(const EnvResults& e, const AgentResult& tuned) {
  const AgentResult* a = e.Find(absl::StrCat("tree-d", tuned.max_depth));
  return a != nullptr && a->method == "bc" ? a : nullptr;
}

EpisodeRange EpisodesOf(const std::vector<const AgentResult*>& agents) {
  if (agents.empty()) return {};
  EpisodeRange range{agents[0]->episodes, agents[0]->episodes, static_cast<int>(agents.size())};
  for (const AgentResult* a : agents) {
    range.fewest = std::min(range.fewest, a->episodes);
    range.most = std::max(range.most, a->episodes);
  }
  return range;
}

EpisodeRange EpisodesOf(const std::vector<AgentResult>& agents) {
  std::vector<const AgentResult*> all;
  for (const AgentResult& a : agents) all.push_back(&a);
  return EpisodesOf(all);
}

std::string EpisodesText(const EpisodeRange& range) {
  if (range.uniform()) return absl::StrCat(range.most, " episodes");
  return absl::StrCat(range.fewest, " to ", range.most, " episodes (the count differs by agent)");
}

}  // namespace xrl::report
