#include "server/http/dashboard_api.h"

#include <google/protobuf/util/json_util.h>
#include <unistd.h>

#include <filesystem>
#include <initializer_list>
#include <nlohmann/json.hpp>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "core/util/base64.h"
#include "core/util/file_io.h"
#include "core/util/subprocess.h"
#include "server/job.h"

namespace xrl::server::http {
namespace {

// The report bundle is parsed in memory: larger ones are refused.
constexpr int64_t kMaxBundleBytes = 256LL << 20;
// A tree's DOT is drawn only below this size (a depth-20 tree is far smaller).
constexpr size_t kMaxDotBytes = 4u << 20;

HttpReply BadParam(const std::string& name, const std::string& why) {
  return ErrorReply(
      grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, absl::StrCat(name, ": ", why)));
}

// 400 naming the first parameter not in `allowed`; else nullopt.
std::optional<HttpReply> CheckParams(const QueryParams& params,
                                     std::initializer_list<const char*> allowed) {
  for (const auto& [name, value] : params) {
    bool known = false;
    for (const char* a : allowed) known = known || name == a;
    if (!known) {
      return BadParam(name.size() > 64 ? name.substr(0, 64) + "..." : name,
                      "unknown query parameter");
    }
  }
  return std::nullopt;
}

// view=basic|full (absent: `absent`).
std::optional<HttpReply> ParseView(const QueryParams& params, v1::JobView absent,
                                   v1::JobView* view) {
  auto it = params.find("view");
  if (it == params.end()) {
    *view = absent;
  } else if (it->second == "basic") {
    *view = v1::JOB_VIEW_BASIC;
  } else if (it->second == "full") {
    *view = v1::JOB_VIEW_FULL;
  } else {
    return BadParam("view", "must be basic or full");
  }
  return std::nullopt;
}

std::string Get(const QueryParams& params, const std::string& name) {
  auto it = params.find(name);
  return it == params.end() ? "" : it->second;
}

HttpReply JsonReply(const google::protobuf::Message& message) {
  return {200, "application/json", ToJson(message)};
}

// A fresh scratch directory under `tmp_dir`, removed when this goes out of scope.
class ScratchDir {
 public:
  explicit ScratchDir(const std::string& tmp_dir) {
    std::string templ = tmp_dir + "/xrl-http-XXXXXX";
    if (mkdtemp(templ.data()) != nullptr) path_ = templ;
  }
  ~ScratchDir() {
    std::error_code ec;
    if (!path_.empty()) std::filesystem::remove_all(path_, ec);
  }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

// The length of the valid UTF-8 sequence at text[i], or 0 when the byte there starts none
// (stray continuation bytes, overlong forms, surrogates and values past U+10FFFF included).
size_t Utf8SequenceAt(std::string_view text, size_t i) {
  const auto byte = [&](size_t k) { return static_cast<unsigned char>(text[k]); };
  const unsigned char b = byte(i);
  if (b < 0x80) return 1;
  size_t n;
  unsigned char low = 0x80, high = 0xBF;  // allowed range of the second byte
  if (b >= 0xC2 && b <= 0xDF) {
    n = 2;
  } else if (b >= 0xE0 && b <= 0xEF) {
    n = 3;
    if (b == 0xE0) low = 0xA0;
    if (b == 0xED) high = 0x9F;
  } else if (b >= 0xF0 && b <= 0xF4) {
    n = 4;
    if (b == 0xF0) low = 0x90;
    if (b == 0xF4) high = 0x8F;
  } else {
    return 0;
  }
  if (i + n > text.size() || byte(i + 1) < low || byte(i + 1) > high) return 0;
  for (size_t k = 2; k < n; ++k) {
    if (byte(i + k) < 0x80 || byte(i + k) > 0xBF) return 0;
  }
  return n;
}

}  // namespace

std::optional<size_t> FirstInvalidUtf8(std::string_view text) {
  for (size_t i = 0; i < text.size();) {
    const size_t n = Utf8SequenceAt(text, i);
    if (n == 0) return i;
    i += n;
  }
  return std::nullopt;
}

std::string EscapeInvalidUtf8(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (size_t i = 0; i < text.size();) {
    const size_t n = Utf8SequenceAt(text, i);
    if (n == 0) {
      absl::StrAppend(&out, absl::StrFormat("\\x%02X", static_cast<unsigned char>(text[i])));
      ++i;
    } else {
      out.append(text.substr(i, n));
      i += n;
    }
  }
  return out;
}

HttpReply ErrorReply(const grpc::Status& status) {
  int http = 500;
  switch (status.error_code()) {
    case grpc::StatusCode::INVALID_ARGUMENT:
    case grpc::StatusCode::OUT_OF_RANGE:
      http = 400;
      break;
    case grpc::StatusCode::NOT_FOUND:
      http = 404;
      break;
    case grpc::StatusCode::FAILED_PRECONDITION:
    case grpc::StatusCode::ALREADY_EXISTS:
    case grpc::StatusCode::ABORTED:
      http = 409;
      break;
    case grpc::StatusCode::UNAUTHENTICATED:
      http = 401;
      break;
    case grpc::StatusCode::PERMISSION_DENIED:
      http = 403;
      break;
    case grpc::StatusCode::RESOURCE_EXHAUSTED:
      http = 429;
      break;
    case grpc::StatusCode::UNAVAILABLE:
      http = 503;
      break;
    case grpc::StatusCode::UNIMPLEMENTED:
      http = 501;
      break;
    default:
      break;
  }
  static const char* const kNames[] = {"OK",
                                       "CANCELLED",
                                       "UNKNOWN",
                                       "INVALID_ARGUMENT",
                                       "DEADLINE_EXCEEDED",
                                       "NOT_FOUND",
                                       "ALREADY_EXISTS",
                                       "PERMISSION_DENIED",
                                       "RESOURCE_EXHAUSTED",
                                       "FAILED_PRECONDITION",
                                       "ABORTED",
                                       "OUT_OF_RANGE",
                                       "UNIMPLEMENTED",
                                       "INTERNAL",
                                       "UNAVAILABLE",
                                       "DATA_LOSS",
                                       "UNAUTHENTICATED"};
  const int code = static_cast<int>(status.error_code());
  // Messages may quote a request (a path, a parameter, a parser's view of a body): bytes that are
  // not UTF-8 are shown as \xHH, never passed on raw nor silently replaced.
  const nlohmann::json body = {{"code", code >= 0 && code <= 16 ? kNames[code] : "UNKNOWN"},
                               {"message", EscapeInvalidUtf8(status.error_message())}};
  return {http, "application/json",
          body.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace)};
}

std::string ToJson(const google::protobuf::Message& message) {
  // xrlctl -o json's options (client/proto_json.cc), so both print the same document.
  google::protobuf::util::JsonPrintOptions options;
  options.preserve_proto_field_names = true;
  options.always_print_primitive_fields = true;
  std::string out;
  if (!google::protobuf::util::MessageToJsonString(message, &out, options).ok()) return "{}";
  return out;
}

DashboardApi::DashboardApi(JobManager* jobs, const ArtifactStore* artifacts,
                           const CurveRecorder* curves, std::string tmp_dir)
    : jobs_(jobs),
      artifacts_(artifacts),
      curves_(curves),
      tmp_dir_(std::move(tmp_dir)),
      job_service_(jobs, artifacts, &open_),
      artifact_service_(jobs, artifacts, &open_),
      env_service_(/*sessions=*/nullptr, &open_) {}

HttpReply DashboardApi::Envs(const QueryParams& params) const {
  if (auto bad = CheckParams(params, {})) return *bad;
  grpc::ServerContext context;
  v1::ListEnvironmentsRequest request;
  v1::ListEnvironmentsResponse response;
  grpc::Status s = env_service_.ListEnvironments(&context, &request, &response);
  return s.ok() ? JsonReply(response) : ErrorReply(s);
}

HttpReply DashboardApi::ListJobs(const QueryParams& params) const {
  if (auto bad =
          CheckParams(params, {"kind", "state", "parent", "page_size", "page_token", "view"}))
    return *bad;
  v1::ListJobsRequest request;
  const std::string kind = Get(params, "kind");
  if (!kind.empty() && !FindJobKind(kind).has_value()) {
    return BadParam("kind",
                    "must be train, collect, distill, evaluate, pipeline, upload or import");
  }
  request.set_kind(kind);
  if (const std::string state = Get(params, "state"); !state.empty()) {
    v1::JobState parsed;
    if (!v1::JobState_Parse(state, &parsed) || parsed == v1::JOB_STATE_UNSPECIFIED) {
      return BadParam("state", "must be QUEUED, RUNNING, SUCCEEDED, FAILED or CANCELLED");
    }
    request.set_state(parsed);
  }
  if (const std::string parent = Get(params, "parent"); !parent.empty()) {
    if (!ValidateJobId(parent).ok()) return BadParam("parent", "not a job id");
    request.set_parent(parent);
  }
  if (const std::string size = Get(params, "page_size"); !size.empty()) {
    int32_t n = 0;
    if (!absl::SimpleAtoi(size, &n)) return BadParam("page_size", "not an integer");
    request.set_page_size(n);  // ListJobs checks the range
  }
  request.set_page_token(Get(params, "page_token"));
  v1::JobView view;
  if (auto bad = ParseView(params, v1::JOB_VIEW_BASIC, &view)) return *bad;
  request.set_view(view);
  grpc::ServerContext context;
  v1::ListJobsResponse response;
  grpc::Status s = job_service_.ListJobs(&context, &request, &response);
  return s.ok() ? JsonReply(response) : ErrorReply(s);
}

HttpReply DashboardApi::GetJob(const std::string& id, const QueryParams& params) const {
  if (auto bad = CheckParams(params, {"view"})) return *bad;
  v1::GetJobRequest request;
  request.set_id(id);
  v1::JobView view;
  if (auto bad = ParseView(params, v1::JOB_VIEW_FULL, &view)) return *bad;
  request.set_view(view);
  grpc::ServerContext context;
  v1::Job response;
  grpc::Status s = job_service_.GetJob(&context, &request, &response);
  return s.ok() ? JsonReply(response) : ErrorReply(s);
}

HttpReply DashboardApi::Curve(const std::string& id, const QueryParams& params) const {
  if (auto bad = CheckParams(params, {})) return *bad;
  v1::GetJobRequest request;
  request.set_id(id);
  grpc::ServerContext context;
  v1::Job job;
  if (grpc::Status s = job_service_.GetJob(&context, &request, &job); !s.ok()) {
    return ErrorReply(s);
  }
  // The finished job's curve, or the points recorded so far. Numbers as numbers: this document
  // is the dashboard's own (no message of the API has a running job's curve).
  nlohmann::json body = {{"curve", nlohmann::json::array()}};
  auto add = [&body](const v1::CurvePoint& p) {
    body["curve"].push_back({{"timesteps", p.timesteps()}, {"mean_return", p.mean_return()}});
  };
  if (job.response().has_train()) {
    for (const v1::CurvePoint& p : job.response().train().curve()) add(p);
  } else {
    for (const v1::CurvePoint& p : curves_->Curve(id)) add(p);
  }
  return {200, "application/json", body.dump()};
}

HttpReply DashboardApi::Rules(const std::string& id, const QueryParams& params) const {
  if (auto bad = CheckParams(params, {"format"})) return *bad;
  const std::string format = Get(params, "format");
  if (!format.empty() && format != "json" && format != "text" && format != "dot") {
    return BadParam("format", "must be json, text or dot");
  }
  v1::GetRulesRequest request;
  request.set_id(id);
  request.set_format(format);
  grpc::ServerContext context;
  v1::GetRulesResponse response;
  grpc::Status s = artifact_service_.GetRules(&context, &request, &response);
  return s.ok() ? JsonReply(response) : ErrorReply(s);
}

HttpReply DashboardApi::TreeSvg(const std::string& id, const QueryParams& params) const {
  if (auto bad = CheckParams(params, {})) return *bad;
  v1::GetRulesRequest request;
  request.set_id(id);
  request.set_format("dot");
  grpc::ServerContext context;
  v1::GetRulesResponse response;
  if (grpc::Status s = artifact_service_.GetRules(&context, &request, &response); !s.ok()) {
    return ErrorReply(s);
  }
  if (response.content().size() > kMaxDotBytes) {
    return ErrorReply(
        grpc::Status(grpc::StatusCode::RESOURCE_EXHAUSTED, "id: tree too large to draw"));
  }
  ScratchDir dir(tmp_dir_);
  if (dir.path().empty()) {
    return ErrorReply(grpc::Status(grpc::StatusCode::INTERNAL, "cannot make a scratch directory"));
  }
  if (absl::Status w = util::WriteFileAtomically(dir.path() + "/tree.dot", response.content());
      !w.ok()) {
    return ErrorReply(grpc::Status(grpc::StatusCode::INTERNAL, std::string(w.message())));
  }
  // The report's renderer and arguments (core/report/render.cc): dot -Tsvg.
  absl::Status ran = util::RunProgram({"dot", "-Tsvg", "-o", "tree.svg", "tree.dot"}, dir.path(),
                                      dir.path() + "/dot.log");
  if (!ran.ok()) {
    return ErrorReply(grpc::Status(grpc::StatusCode::INTERNAL, std::string(ran.message())));
  }
  absl::StatusOr<std::string> svg = util::ReadFile(dir.path() + "/tree.svg");
  if (!svg.ok()) {
    return ErrorReply(
        grpc::Status(grpc::StatusCode::INTERNAL, std::string(svg.status().message())));
  }
  return {200, "image/svg+xml", *std::move(svg)};
}

HttpReply DashboardApi::Report(const std::string& id, const QueryParams& params) const {
  if (auto bad = CheckParams(params, {})) return *bad;
  v1::GetJobRequest request;
  request.set_id(id);
  request.set_view(v1::JOB_VIEW_BASIC);
  grpc::ServerContext context;
  v1::Job job;
  if (grpc::Status s = job_service_.GetJob(&context, &request, &job); !s.ok()) {
    return ErrorReply(s);
  }
  if (FindJobKind(job.kind()) != JobKindId::kPipeline || job.state() != v1::SUCCEEDED) {
    return ErrorReply(grpc::Status(grpc::StatusCode::FAILED_PRECONDITION,
                                   absl::StrCat("id: job ", id,
                                                " is not a SUCCEEDED pipeline: it "
                                                "has no report")));
  }
  absl::StatusOr<int64_t> size = artifacts_->Size(id);
  if (!size.ok())
    return ErrorReply(
        grpc::Status(grpc::StatusCode::INTERNAL, std::string(size.status().message())));
  if (*size > kMaxBundleBytes) {
    return ErrorReply(
        grpc::Status(grpc::StatusCode::RESOURCE_EXHAUSTED,
                     "id: report bundle too large to serve (xrlctl report download)"));
  }
  absl::StatusOr<nlohmann::json> bundle = artifacts_->Read(id);
  if (!bundle.ok()) {
    return ErrorReply(
        grpc::Status(grpc::StatusCode::INTERNAL, std::string(bundle.status().message())));
  }
  // {"format": "xrl.report_bundle", "files": [{"path", "base64"}, ...]}, written by this server;
  // read with type checks all the same (operator[] and value() would throw on a wrong type).
  const nlohmann::json& doc = *bundle;
  if (doc.is_object() && doc.contains("files") && doc["files"].is_array()) {
    for (const nlohmann::json& file : doc["files"]) {
      if (!file.is_object() || !file.contains("path") || file["path"] != "index.html" ||
          !file.contains("base64") || !file["base64"].is_string()) {
        continue;
      }
      absl::StatusOr<std::string> page = util::Base64Decode(file["base64"].get<std::string>());
      if (!page.ok()) break;
      return {200, "text/html; charset=utf-8", *std::move(page)};
    }
  }
  return ErrorReply(
      grpc::Status(grpc::StatusCode::DATA_LOSS, "the report bundle has no index.html"));
}

HttpReply DashboardApi::Explain(const std::string& body) const {
  // Refused before parsing, so that no parser's message quotes the bad bytes back.
  if (const std::optional<size_t> bad = FirstInvalidUtf8(body); bad.has_value()) {
    return ErrorReply(grpc::Status(
        grpc::StatusCode::INVALID_ARGUMENT,
        absl::StrFormat("body: not valid UTF-8 (byte %d, 0x%02X, starts no UTF-8 character)", *bad,
                        static_cast<unsigned char>(body[*bad]))));
  }
  v1::ExplainRequest request;
  google::protobuf::util::JsonParseOptions options;  // unknown fields are refused
  if (auto s = google::protobuf::util::JsonStringToMessage(body, &request, options); !s.ok()) {
    return ErrorReply(
        grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                     absl::StrCat("body: not an ExplainRequest: ", std::string(s.message()))));
  }
  grpc::ServerContext context;
  v1::ExplainResponse response;
  grpc::Status s = artifact_service_.Explain(&context, &request, &response);
  return s.ok() ? JsonReply(response) : ErrorReply(s);
}

}  // namespace xrl::server::http
