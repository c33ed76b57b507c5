// How xrlctl shows jobs: protobuf's JSON mapping for -o json (proto_json.h), key/value tables
// of the typed fields (job_fields.h) and progress lines otherwise.
#ifndef XRL_CLIENT_JOB_PRINTER_H_
#define XRL_CLIENT_JOB_PRINTER_H_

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
// (ID, KIND, STATE, PROGRESS, ENV, PARENT).
void PrintJobList(const v1::ListJobsResponse& list, const GlobalOptions& global, std::ostream& out);

// "j… train RUNNING  42% timesteps=43008/100352 episodes=312 mean_return=187.3 ...".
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

}  // namespace xrl::client

#endif  // XRL_CLIENT_JOB_PRINTER_H_
