// A pipeline's agents (teacher and students) for people: one line per agent as its evaluation
// finishes, and the results table of a finished pipeline.
#ifndef XRL_CLIENT_AGENT_TABLE_H_
#define XRL_CLIENT_AGENT_TABLE_H_

#include <ostream>
#include <string>
#include <vector>

#include "xrl/v1/jobs.pb.h"

namespace xrl::client {

// "CartPole-v1     tree d3              return    500.0 ±    0.0  fidelity 98.5%  leaves 8".
std::string AgentLine(const v1::AgentResult& agent);

// "<env_id>/<name>": what identifies an agent across updates.
std::string AgentKey(const v1::AgentResult& agent);

// Every environment's agents, in the result's order.
std::vector<v1::AgentResult> AgentsOf(const v1::PipelineResult& result);

// ENV, AGENT, MEAN RETURN, STD, FIDELITY, LEAVES, DEPTH, FIT TIME ("-" where it does not apply;
// the teacher's fit time in seconds, the students' in milliseconds).
void PrintAgentTable(const std::vector<v1::AgentResult>& agents, std::ostream& out);

}  // namespace xrl::client

#endif  // XRL_CLIENT_AGENT_TABLE_H_
