// How xrlctl shows jobs: JSON objects for -o json, short tables and progress lines otherwise.
#ifndef XRL_CLIENT_JOB_PRINTER_H_
#define XRL_CLIENT_JOB_PRINTER_H_

#include <nlohmann/json.hpp>
#include <ostream>
#include <string>
#include <vector>

#include "client/global_options.h"
#include "xrl/v1/jobs.pb.h"

namespace xrl::client {

// {"id", "kind", "state", "done", "progress", "spec", "metrics", "result" (when succeeded),
//  "error" {"code", "message"} (when failed or cancelled), timestamps}.
nlohmann::json JobToJson(const v1::Job& job);

// One job: the JSON object with -o json, else a key/value table with the result.
void PrintJob(const v1::Job& job, const GlobalOptions& global, std::ostream& out);
void PrintJobs(const std::vector<v1::Job>& jobs, const GlobalOptions& global, std::ostream& out);

// "j… train RUNNING 42% timesteps=42000 mean_return=187.3".
std::string ProgressLine(const v1::Job& job);

// Shows a job's updates on stderr: a redrawn progress bar when stderr is a terminal, else one
// ProgressLine per update.
class ProgressReporter {
 public:
  ProgressReporter();
  void Update(const v1::Job& job);
  // Ends the bar's line (terminal only).
  ~ProgressReporter();

 private:
  bool terminal_;
  bool drawn_ = false;
};

const char* StateName(v1::JobState state);

}  // namespace xrl::client

#endif  // XRL_CLIENT_JOB_PRINTER_H_
