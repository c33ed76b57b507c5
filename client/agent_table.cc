#include "client/agent_table.h"

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "client/table_printer.h"

namespace xrl::client {
namespace {

// Agreement with the teacher as a percentage; for continuous actions the distance (mean absolute
// action difference) and R^2 instead.
std::string Fidelity(const v1::AgentResult& agent) {
  if (agent.has_action_mae()) {
    return agent.has_action_r_squared()
               ? absl::StrFormat("mae %.4f r2 %.3f", agent.action_mae(), agent.action_r_squared())
               : absl::StrFormat("mae %.4f", agent.action_mae());
  }
  return agent.has_fidelity() ? absl::StrFormat("%.1f%%", 100.0 * agent.fidelity()) : "-";
}

bool IsTeacher(const v1::AgentResult& agent) { return agent.name() == "teacher"; }

std::string FitTime(const v1::AgentResult& agent) {
  return IsTeacher(agent) ? absl::StrFormat("%.2f s", agent.fit_seconds())
                          : absl::StrFormat("%.2f ms", 1000.0 * agent.fit_seconds());
}

}  // namespace

std::string AgentKey(const v1::AgentResult& agent) {
  return absl::StrCat(agent.env_id(), "/", agent.name());
}

std::string AgentLine(const v1::AgentResult& agent) {
  std::string line = absl::StrFormat("%-15s %-20s return %8.1f ± %6.1f", agent.env_id(),
                                     agent.label(), agent.mean_return(), agent.std_return());
  if (agent.has_fidelity() || agent.has_action_mae()) {
    absl::StrAppend(&line, "  fidelity ", Fidelity(agent));
  }
  if (agent.n_leaves() > 0) absl::StrAppend(&line, "  leaves ", agent.n_leaves());
  return line;
}

std::vector<v1::AgentResult> AgentsOf(const v1::PipelineResult& result) {
  std::vector<v1::AgentResult> agents;
  for (const v1::PipelineEnvResult& env : result.envs()) {
    for (const v1::AgentResult& agent : env.agents()) {
      agents.push_back(agent);
      // AgentResult names its environment; fill it from the env for a server that does not.
      if (agents.back().env_id().empty()) agents.back().set_env_id(env.env_id());
    }
  }
  return agents;
}

void PrintAgentTable(const std::vector<v1::AgentResult>& agents, std::ostream& out) {
  TablePrinter table(
      {"ENV", "AGENT", "MEAN RETURN", "STD", "FIDELITY", "LEAVES", "DEPTH", "FIT TIME"});
  for (const v1::AgentResult& agent : agents) {
    const bool tree = agent.n_leaves() > 0;
    table.AddRow({agent.env_id(), agent.label(), absl::StrFormat("%.1f", agent.mean_return()),
                  absl::StrFormat("%.1f", agent.std_return()), Fidelity(agent),
                  tree ? absl::StrCat(agent.n_leaves()) : "-",
                  tree ? absl::StrCat(agent.depth()) : "-", FitTime(agent)});
  }
  table.Print(out);
}

}  // namespace xrl::client
