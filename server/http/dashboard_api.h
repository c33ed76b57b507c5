// The dashboard's JSON API: each route calls the same gRPC service implementations xrld serves
// (in-process, on an unauthenticated instance: the HTTP layer checks the token itself) and prints
// their response messages with protobuf's JSON mapping and xrlctl -o json's options, so the page
// shows exactly what `xrlctl -o json` prints. Independent of the HTTP library: routes take the
// query parameters and the body and return a reply.
#ifndef XRL_SERVER_HTTP_DASHBOARD_API_H_
#define XRL_SERVER_HTTP_DASHBOARD_API_H_

#include <map>
#include <optional>
#include <string>
#include <string_view>

#include "server/artifact_service.h"
#include "server/artifact_store.h"
#include "server/auth.h"
#include "server/environment_service.h"
#include "server/http/curve_recorder.h"
#include "server/job_manager.h"
#include "server/job_service.h"

namespace xrl::server::http {

struct HttpReply {
  int status = 200;
  std::string content_type = "application/json";
  std::string body;
};

// Query parameters, each given once (the HTTP layer refuses repeats with 400).
using QueryParams = std::map<std::string, std::string>;

// A JSON error reply {"code": "INVALID_ARGUMENT", "message": ...} with the HTTP status of `status`
// (INVALID_ARGUMENT 400, NOT_FOUND 404, FAILED_PRECONDITION 409, UNAUTHENTICATED 401,
// RESOURCE_EXHAUSTED 429, UNAVAILABLE 503, others 500).
HttpReply ErrorReply(const grpc::Status& status);

// The offset of the first byte of `text` that starts no valid UTF-8 character, if any.
std::optional<size_t> FirstInvalidUtf8(std::string_view text);
// `text` with every such byte written as the four characters \xHH.
std::string EscapeInvalidUtf8(std::string_view text);
// `message` printed with xrlctl -o json's options (field names as in the .proto, defaults shown).
std::string ToJson(const google::protobuf::Message& message);

// Thread-safe.
class DashboardApi {
 public:
  // All must outlive the API. `tmp_dir` is scratch space for drawing trees with Graphviz.
  DashboardApi(JobManager* jobs, const ArtifactStore* artifacts, const CurveRecorder* curves,
               std::string tmp_dir);

  // GET /api/v1/jobs?kind=&state=&parent=&page_size=&page_token=&view=basic|full
  // -> ListJobsResponse.
  HttpReply ListJobs(const QueryParams& params) const;
  // GET /api/v1/jobs/{id}?view=basic|full -> Job.
  HttpReply GetJob(const std::string& id, const QueryParams& params) const;
  // GET /api/v1/envs -> ListEnvironmentsResponse (the pages name features and actions from it).
  HttpReply Envs(const QueryParams& params) const;
  // GET /api/v1/jobs/{id}/curve -> {"curve": [CurvePoint...]}: a running train job's points so
  // far (CurveRecorder), a finished one's TrainResult.curve; neither has a point before the
  // first episode has ended.
  HttpReply Curve(const std::string& id, const QueryParams& params) const;
  // GET /api/v1/jobs/{id}/rules?format=json|text|dot -> GetRulesResponse.
  HttpReply Rules(const std::string& id, const QueryParams& params) const;
  // GET /api/v1/jobs/{id}/tree.svg: the tree drawn by Graphviz from its DOT rules, as the report
  // draws it (image/svg+xml).
  HttpReply TreeSvg(const std::string& id, const QueryParams& params) const;
  // GET /api/v1/jobs/{id}/report: a SUCCEEDED pipeline's report page (the bundle's index.html,
  // self-contained).
  HttpReply Report(const std::string& id, const QueryParams& params) const;
  // POST /api/v1/explain with an ExplainRequest as JSON -> ExplainResponse.
  HttpReply Explain(const std::string& body) const;

  JobManager* jobs() const { return jobs_; }

 private:
  JobManager* const jobs_;
  const ArtifactStore* const artifacts_;
  const CurveRecorder* const curves_;
  const std::string tmp_dir_;
  const TokenAuth open_;  // no token: the HTTP layer has checked it
  mutable JobServiceImpl job_service_;
  mutable ArtifactServiceImpl artifact_service_;
  // ListEnvironments only, which needs no session manager.
  mutable EnvironmentServiceImpl env_service_;
};

}  // namespace xrl::server::http

#endif  // XRL_SERVER_HTTP_DASHBOARD_API_H_
