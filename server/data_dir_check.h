// xrld --check: verifies a data dir (jobs.db and artifacts/, the SQLite mode's layout) and reports
// every problem, changing nothing. A shared PostgreSQL store is checked by
// PgJobStore::CheckReadOnly into the same report.
#ifndef XRL_SERVER_DATA_DIR_CHECK_H_
#define XRL_SERVER_DATA_DIR_CHECK_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "server/job_kind_id.h"

namespace xrl::server {

struct DataDirReport {
  int jobs = 0;       // rows of jobs.db read
  int artifacts = 0;  // artifact files verified against their SHA-256
  // One line per problem, naming the job or the file: a row that does not parse, a SUCCEEDED
  // job whose artifact is missing, has no recorded digest or does not match it, an artifact or
  // digest file no SUCCEEDED job owns (temporary files left by a crash included), and a file or
  // directory others may read (wider than 0600 / 0700).
  std::vector<std::string> problems;
};

// Reads `data_dir` without writing to it (jobs.db is opened read-only). NotFoundError when
// `data_dir` is not a directory; everything else found is a problem in the report.
absl::StatusOr<DataDirReport> CheckDataDir(const std::string& data_dir);

// True for the job kinds whose SUCCEEDED jobs store an artifact: all but evaluate
// (server/jobs/evaluate.cc makes none).
bool KindStoresArtifact(JobKindId kind);

}  // namespace xrl::server

#endif  // XRL_SERVER_DATA_DIR_CHECK_H_
