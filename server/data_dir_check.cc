#include "server/data_dir_check.h"

#include <filesystem>
#include <map>
#include <set>

#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "server/job.h"
#include "server/local_artifact_store.h"
#include "server/sqlite_job_store.h"

namespace xrl::server {
namespace {

namespace fs = std::filesystem;

// Adds a problem when `path` (not followed if a symlink) grants anything to group or others.
void CheckMode(const fs::path& path, DataDirReport* report) {
  std::error_code ec;
  const fs::file_status status = fs::symlink_status(path, ec);
  if (ec || status.type() == fs::file_type::not_found) return;
  const bool dir = status.type() == fs::file_type::directory;
  const auto mode = static_cast<unsigned>(status.permissions());
  if ((mode & 077) == 0) return;
  report->problems.push_back(absl::StrFormat("%s: mode %04o is wider than %s (chmod %s '%s')",
                                             path.string(), mode & 07777, dir ? "0700" : "0600",
                                             dir ? "700" : "600", path.string()));
}

// Splits an artifact directory entry "<id>.json" / "<id>.sha256" into the id; empty for
// anything else (temporary files included).
std::string ArtifactOwner(const std::string& name) {
  for (const char* suffix : {".json", ".sha256"}) {
    const std::string s = suffix;
    if (name.size() > s.size() && name.compare(name.size() - s.size(), s.size(), s) == 0) {
      const std::string id = name.substr(0, name.size() - s.size());
      if (ValidateJobId(id).ok()) return id;
    }
  }
  return "";
}

}  // namespace

bool KindStoresArtifact(JobKindId kind) { return kind != JobKindId::kEvaluate; }

absl::StatusOr<DataDirReport> CheckDataDir(const std::string& data_dir) {
  std::error_code ec;
  if (!fs::is_directory(data_dir, ec)) {
    return absl::NotFoundError(absl::StrCat("--data-dir '", data_dir, "' is not a directory"));
  }
  DataDirReport report;
  const fs::path root(data_dir);
  const fs::path db = root / "jobs.db";
  const fs::path artifact_dir = root / "artifacts";
  for (const fs::path& p : {root, artifact_dir, root / "scratch", db,
                            fs::path(db.string() + "-wal"), fs::path(db.string() + "-shm")}) {
    CheckMode(p, &report);
  }

  // Jobs: every row parses; a SUCCEEDED one's artifact exists and matches its digest.
  std::map<std::string, JobKindId> succeeded;  // id -> kind
  std::set<std::string> damaged;               // reported already, with their files
  if (!fs::exists(db, ec)) {
    report.problems.push_back(absl::StrCat(db.string(), ": missing (no job database)"));
  } else {
    absl::StatusOr<std::vector<SqliteJobStore::RowCheck>> rows =
        SqliteJobStore::ScanReadOnly(db.string());
    if (!rows.ok()) {
      report.problems.push_back(std::string(rows.status().message()));
    } else {
      for (const SqliteJobStore::RowCheck& row : *rows) {
        ++report.jobs;
        if (!row.problem.ok()) {
          report.problems.push_back(
              absl::StrCat("job ", row.id, ": damaged row: ", row.problem.message()));
          damaged.insert(row.id);
        } else if (row.state == v1::SUCCEEDED) {
          succeeded[row.id] = row.kind;
        }
      }
    }
  }
  const LocalArtifactStore artifacts(artifact_dir.string());
  for (const auto& [id, kind] : succeeded) {
    if (!KindStoresArtifact(kind)) continue;
    const fs::path file = artifact_dir / (id + ".json");
    const fs::path digest = artifact_dir / (id + ".sha256");
    if (!fs::exists(file, ec)) {
      report.problems.push_back(absl::StrCat("job ", id, " (", JobKindName(kind),
                                             ", SUCCEEDED): its artifact ", file.string(),
                                             " is missing"));
      continue;
    }
    ++report.artifacts;
    if (!fs::exists(digest, ec)) {
      report.problems.push_back(absl::StrCat("job ", id, " (", JobKindName(kind),
                                             ", SUCCEEDED): no recorded SHA-256 (", digest.string(),
                                             " is missing)"));
    } else if (absl::Status s = artifacts.Verify(id); !s.ok()) {
      // The store's message names the job only (what clients see); the operator gets the file.
      report.problems.push_back(absl::StrCat("job ", id, " (", JobKindName(kind), ", SUCCEEDED): ",
                                             s.message(), " (", file.string(), ")"));
    }
  }

  // scratch/: every run-<pid> directory and what is in it, at the same modes (report pages and
  // downloads pass through it); what is not a run-<pid> directory is a stranger.
  const fs::path scratch = root / "scratch";
  if (fs::is_directory(scratch, ec)) {
    std::set<fs::path> entries;
    for (const fs::directory_entry& entry : fs::directory_iterator(scratch, ec)) {
      entries.insert(entry.path());
    }
    for (const fs::path& run : entries) {
      const std::string name = run.filename().string();
      int64_t pid = 0;
      if (!absl::StartsWith(name, "run-") || !absl::SimpleAtoi(name.substr(4), &pid) ||
          !fs::is_directory(fs::symlink_status(run, ec))) {
        report.problems.push_back(absl::StrCat(
            run.string(), ": not a run-<pid> scratch directory (removed at the next start)"));
        continue;
      }
      CheckMode(run, &report);
      for (auto it = fs::recursive_directory_iterator(run, ec);
           !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
        CheckMode(it->path(), &report);
      }
    }
    if (ec) {
      report.problems.push_back(
          absl::StrCat(scratch.string(), ": cannot be listed: ", ec.message()));
    }
  }

  // Files in artifacts/ that no SUCCEEDED job owns, and their modes.
  if (fs::is_directory(artifact_dir, ec)) {
    std::set<fs::path> entries;
    for (const fs::directory_entry& entry : fs::directory_iterator(artifact_dir, ec)) {
      entries.insert(entry.path());
    }
    for (const fs::path& path : entries) {
      CheckMode(path, &report);
      const std::string id = ArtifactOwner(path.filename().string());
      if (id.empty()) {
        report.problems.push_back(
            absl::StrCat(path.string(),
                         ": not an artifact or digest (a temporary file left by a "
                         "crash, or a stranger)"));
      } else if (!damaged.contains(id) &&
                 (!succeeded.contains(id) || !KindStoresArtifact(succeeded[id]))) {
        report.problems.push_back(
            absl::StrCat(path.string(), ": orphan: no SUCCEEDED job ", id, " owns it"));
      }
    }
    if (ec) {
      report.problems.push_back(
          absl::StrCat(artifact_dir.string(), ": cannot be listed: ", ec.message()));
    }
  } else if (!succeeded.empty()) {
    report.problems.push_back(absl::StrCat(artifact_dir.string(), ": missing"));
  }
  return report;
}

}  // namespace xrl::server
