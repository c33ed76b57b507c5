// How xrlctl shows jobs: protobuf's JSON mapping for -o json (proto_json.h), key/value tables
// of the typed fields (job_fields.h) and progress lines otherwise.
#ifndef XRL_CLIENT_JOB_PRINTER_H_
#define XRL_CLIENT_JOB_PRINTER_H_

#include <cstdint>
#include <functional>
#include <ostream>
#include <string>

#include "client/global_options.h"
#include "xrl/v1/jobs.pb.h"

namespace xrl::client {

// `message` as one line of proto JSON (MessageToJson); CommandError(kExitFailure) if it cannot
// be printed. The one JSON printer of the job and artifact verbs' -o json (rules and artifact
// downloads are documents, written as they are).
void PrintMessageJson(const google::protobuf::Message& message, std::ostream& out);

// One job: its JSON with -o json; else a FIELD/VALUE table (id, kind, state, progress, spec.*,
// metrics.* while it runs, result.* when the view holds it, error), followed for a pipeline by
// its results table.
void PrintJob(const v1::Job& job, const GlobalOptions& global, std::ostream& out);

// A whole listing (every page): the ListJobsResponse's JSON with -o json, else one row per job
// (ID, KIND, STATE, PROGRESS, ENV, CREATED, DURATION, PARENT). CREATED is the local time
// (JobTimes); `now_ms` (Unix epoch ms) ends the DURATION of a job still running.
void PrintJobList(const v1::ListJobsResponse& list, const GlobalOptions& global, std::ostream& out,
                  int64_t now_ms);
void PrintJobList(const v1::ListJobsResponse& list, const GlobalOptions& global, std::ostream& out);

// "2026-12-22 13:05:09" (UTC when `utc`, else the local time zone) for a Unix epoch ms; "-"
// for 0.
std::string CreatedCell(int64_t epoch_ms, bool utc = false);
// How long a job ran: from start to end, or to `now_ms` while it runs ("1.2s", "4m05s",
// "2h03m"); "-" when it has not started.
std::string DurationCell(const v1::Job& job, int64_t now_ms);

// "j… train RUNNING  42% timesteps=43008/100352 episodes=312 mean_return=187.3 ...".
std::string ProgressLine(const v1::Job& job);

// Shows a job's updates on stderr: a redrawn progress bar when stderr is a terminal, else a
// ProgressLine for the first update, for every change of state, and otherwise at most one per
// kLogInterval (a log or a pipe gets a few lines, not one per PPO iteration).
class ProgressReporter {
 public:
  static constexpr double kLogIntervalSeconds = 5.0;

  ProgressReporter();
  // For tests: `terminal` as if isatty said so, lines to `out`, `now` in seconds.
  ProgressReporter(bool terminal, std::ostream& out, std::function<double()> now);
  void Update(const v1::Job& job);
  // Ends the bar's line (terminal only).
  ~ProgressReporter();

 private:
  bool terminal_;
  std::ostream& out_;
  std::function<double()> now_;
  bool drawn_ = false;
  bool logged_any_ = false;
  v1::JobState last_state_ = v1::JOB_STATE_UNSPECIFIED;
  double last_line_at_ = 0;
};

}  // namespace xrl::client

#endif  // XRL_CLIENT_JOB_PRINTER_H_
