// xrlctl datasets upload, rules get, explain and artifacts download.
#include <fstream>
#include <iostream>
#include <memory>

#include "absl/strings/str_cat.h"
#include "client/command_error.h"
#include "client/commands.h"
#include "client/connection.h"
#include "client/job_printer.h"
#include "core/util/file_io.h"

namespace xrl::client {
namespace {

struct ArtifactArgs {
  std::string id;
  std::string file;
  std::string env_id;
  std::string format = "json";
  std::string out;
  std::vector<float> obs;
};

// Writes `content` to `path`, or to stdout when `path` is empty.
void Emit(const std::string& content, const std::string& path) {
  if (path.empty()) {
    std::cout << content;
    if (!content.empty() && content.back() != '\n') std::cout << "\n";
    return;
  }
  ThrowIfError(util::WriteFileAtomically(path, content), absl::StrCat("--out ", path));
}

}  // namespace

void RegisterArtifactVerbs(CLI::App& app, const GlobalOptions& global) {
  auto args = std::make_shared<ArtifactArgs>();

  CLI::App* datasets = app.add_subcommand("datasets", "Datasets");
  datasets->require_subcommand(1);
  CLI::App* upload = datasets->add_subcommand("upload", "Upload a CSV dataset");
  upload->add_option("FILE", args->file, "CSV: obs_0..obs_{k-1},action[,...]")
      ->required()
      ->check(CLI::ExistingFile);
  upload->add_option("--env", args->env_id, "Environment id")->required();
  upload->callback([&global, args] {
    absl::StatusOr<std::string> csv = util::ReadFile(args->file);
    ThrowIfError(csv.status(), "datasets upload");
    absl::StatusOr<v1::Job> job = MakeArtifactClient(global).UploadDataset(args->env_id, *csv);
    ThrowIfError(job.status(), absl::StrCat("datasets upload ", args->file));
    PrintJob(*job, global, std::cout);
  });

  CLI::App* rules = app.add_subcommand("rules", "Rules of distilled trees");
  rules->require_subcommand(1);
  CLI::App* get = rules->add_subcommand("get", "Print or save a tree's rules");
  get->add_option("ID", args->id, "Id of a distill job")->required();
  get->add_option("--format", args->format, "json, text or dot")
      ->check(CLI::IsMember({"json", "text", "dot"}))
      ->capture_default_str();
  get->add_option("--out", args->out, "Write to this file instead of stdout");
  get->callback([&global, args] {
    absl::StatusOr<v1::GetRulesResponse> r =
        MakeArtifactClient(global).GetRules(args->id, args->format);
    ThrowIfError(r.status(), "rules get");
    Emit(r->content(), args->out);
  });

  CLI::App* explain = app.add_subcommand("explain", "Explain one decision of a teacher or student");
  explain->add_option("ID", args->id, "Id of a train or distill job")->required();
  explain->add_option("--obs", args->obs, "Observation, comma-separated")
      ->required()
      ->delimiter(',');
  explain->callback([&global, args] {
    absl::StatusOr<v1::ExplainResponse> r = MakeArtifactClient(global).Explain(args->id, args->obs);
    ThrowIfError(r.status(), "explain");
    const nlohmann::json e = nlohmann::json::parse(r->explanation_json());
    if (global.output == "json") {
      std::cout << e.dump() << "\n";
      return;
    }
    std::cout << "action: " << r->action() << " (" << r->action_name() << ")\n";
    if (e.contains("path")) {
      for (const auto& step : e["path"])
        std::cout << "  because " << step["text"].get<std::string>() << "\n";
    }
    if (e.contains("contributions")) {
      for (const auto& c : e["contributions"]) {
        std::cout << "  " << c["action_name"].get<std::string>() << ": logit " << c["logit"]
                  << "\n";
      }
    }
    if (e.contains("value")) std::cout << "  value estimate " << e["value"] << "\n";
  });

  CLI::App* artifacts = app.add_subcommand("artifacts", "Job artifacts");
  artifacts->require_subcommand(1);
  CLI::App* download = artifacts->add_subcommand("download", "Download a job's artifact (JSON)");
  download->add_option("ID", args->id, "Job id")->required();
  download->add_option("--out", args->out, "Destination file")->required();
  download->callback([&global, args] {
    absl::StatusOr<std::string> bytes = MakeArtifactClient(global).Download(args->id);
    ThrowIfError(bytes.status(), "artifacts download");
    Emit(*bytes, args->out);
  });
}

}  // namespace xrl::client
