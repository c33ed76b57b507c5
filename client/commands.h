// Registration of xrlctl's verbs; each lives in its own file.
#ifndef XRL_CLIENT_COMMANDS_H_
#define XRL_CLIENT_COMMANDS_H_

#include <CLI/CLI.hpp>

#include "client/global_options.h"

namespace xrl::client {

// `envs list`. `envs` is the parent subcommand.
void RegisterEnvsList(CLI::App& envs, const GlobalOptions& global);
// `envs add ID --target HOST:PORT [--ppo-preset BUILTIN_ID]`, `envs remove ID`.
void RegisterEnvsAdd(CLI::App& envs, const GlobalOptions& global);
void RegisterEnvsRemove(CLI::App& envs, const GlobalOptions& global);
// `env reset ENV_ID (--seed S | --state V,...)`.
void RegisterEnvReset(CLI::App& env, const GlobalOptions& global);
// `env replay FILE.jsonl [--out OUT.jsonl]`.
void RegisterEnvReplay(CLI::App& env, const GlobalOptions& global);
// `submit train|collect|distill|evaluate ... [--wait|--watch]`; `submit` is the parent.
void RegisterSubmitTrain(CLI::App& submit, const GlobalOptions& global);
void RegisterSubmitCollect(CLI::App& submit, const GlobalOptions& global);
void RegisterSubmitDistill(CLI::App& submit, const GlobalOptions& global);
void RegisterSubmitEvaluate(CLI::App& submit, const GlobalOptions& global);
// `jobs list [--view basic|full] [--page-size N] ...`, `jobs get ID [--view full|basic]`,
// `jobs watch|cancel|delete ID`; `jobs` is the parent.
void RegisterJobsList(CLI::App& jobs, const GlobalOptions& global);
void RegisterJobsGet(CLI::App& jobs, const GlobalOptions& global);
void RegisterJobsWatch(CLI::App& jobs, const GlobalOptions& global);
void RegisterJobsCancel(CLI::App& jobs, const GlobalOptions& global);
void RegisterJobsDelete(CLI::App& jobs, const GlobalOptions& global);
// `datasets upload FILE --env ENV`, `rules get ID`, `explain ID --obs ...`,
// `artifacts download ID --out FILE`.
void RegisterDatasetsUpload(CLI::App& app, const GlobalOptions& global);
void RegisterTeachersImport(CLI::App& app, const GlobalOptions& global);
void RegisterRulesGet(CLI::App& app, const GlobalOptions& global);
void RegisterExplain(CLI::App& app, const GlobalOptions& global);
// `explain regions ID [--where Q] [--action A]`; `explain` is the parent.
void RegisterExplainRegions(CLI::App& explain, const GlobalOptions& global);
void RegisterArtifactsDownload(CLI::App& app, const GlobalOptions& global);
// `pipeline --env ENV|all [--watch|--wait] [--out DIR]`.
void RegisterPipeline(CLI::App& app, const GlobalOptions& global);
// `report download ID [--out DIR]`.
void RegisterReportDownload(CLI::App& app, const GlobalOptions& global);

}  // namespace xrl::client

#endif  // XRL_CLIENT_COMMANDS_H_
