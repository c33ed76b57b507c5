// xrlctl teachers import: import an ONNX policy as a teacher (an "import" job).
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "absl/strings/str_cat.h"
#include "client/bounded_read.h"
#include "client/command_error.h"
#include "client/commands.h"
#include "client/connection.h"
#include "client/job_printer.h"
#include "core/util/json_reader.h"

namespace xrl::client {
namespace {

// The server's model limit (ArtifactService.ImportTeacher), and a bound on the normaliser file.
constexpr size_t kMaxModelBytes = size_t{64} << 20;
constexpr size_t kMaxObsNormBytes = size_t{1} << 20;

struct ImportArgs {
  std::string file;
  std::string env_id;
  std::string obs_norm;
  std::string output;
  std::string output_kind = "auto";
};

// The VecNormalize file {"mean": [..], "var": [..], "clip_obs"?, "epsilon"?} as the typed message;
// the server checks the values.
absl::StatusOr<v1::VecNormalizeStats> ReadObsNorm(const std::string& path) {
  absl::StatusOr<std::string> text = ReadFileAtMost(path, kMaxObsNormBytes);
  if (!text.ok()) return text.status();
  const nlohmann::json j = nlohmann::json::parse(*text, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) {
    return absl::InvalidArgumentError(absl::StrCat("--obs-norm: '", path, "' is not JSON"));
  }
  util::JsonReader r(j, "--obs-norm");
  std::vector<double> mean, var;
  double clip_obs = 0.0, epsilon = 0.0;
  r.Read("mean", &mean);
  r.Read("var", &var);
  const bool has_clip = r.ReadOptional("clip_obs", &clip_obs);
  const bool has_epsilon = r.ReadOptional("epsilon", &epsilon);
  r.RejectUnknownKeys();
  if (!r.ok()) return r.status();
  v1::VecNormalizeStats out;
  for (double v : mean) out.add_mean(v);
  for (double v : var) out.add_var(v);
  if (has_clip) out.set_clip_obs(clip_obs);
  if (has_epsilon) out.set_epsilon(epsilon);
  return out;
}

}  // namespace

void RegisterTeachersImport(CLI::App& app, const GlobalOptions& global) {
  auto args = std::make_shared<ImportArgs>();
  CLI::App* teachers = app.add_subcommand("teachers", "Teachers trained elsewhere");
  teachers->require_subcommand(1);
  CLI::App* import =
      teachers->add_subcommand("import", "Import an ONNX MLP policy as a teacher (at most 64 MiB)");
  import->add_option("FILE", args->file, "ONNX model (.onnx)")
      ->required()
      ->check(CLI::ExistingFile);
  import
      ->add_option("--env", args->env_id,
                   "Environment id (discrete actions: logits, probabilities or an index; "
                   "continuous actions: the action, clipped to the bounds)")
      ->required();
  import
      ->add_option("--obs-norm", args->obs_norm,
                   "VecNormalize statistics JSON: {\"mean\": [..], \"var\": [..], "
                   "\"clip_obs\": 10, \"epsilon\": 1e-8}")
      ->check(CLI::ExistingFile);
  import->add_option("--output", args->output,
                     "Graph output that decides the action (default: the first)");
  import
      ->add_option("--output-kind", args->output_kind,
                   "What the output holds (continuous actions: auto or action)")
      ->check(CLI::IsMember({"auto", "logits", "probabilities", "action"}));
  import->callback([&global, args] {
    absl::StatusOr<std::string> onnx = ReadFileAtMost(args->file, kMaxModelBytes);
  ThrowIfError(onnx.status(), "teachers import");
  v1::ImportTeacherChunk header;
  header.set_env_id(args->env_id);
  header.set_output(args->output);
  header.set_output_kind(args->output_kind);
  if (!args->obs_norm.empty()) {
    absl::StatusOr<v1::VecNormalizeStats> norm = ReadObsNorm(args->obs_norm);
    ThrowIfError(norm.status(), "teachers import");
    *header.mutable_obs_norm() = *std::move(norm);
  }
  absl::StatusOr<v1::Job> job = MakeArtifactClient(global).ImportTeacher(header, *onnx);
  ThrowIfError(job.status(), absl::StrCat("teachers import ", args->file));
  PrintJob(*job, global, std::cout);
});
}  // namespace xrl::client

}  // namespace xrl::client
