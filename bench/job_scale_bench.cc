// Job-layer scale benchmark against a running xrld: idle memory after 10 and after N small
// finished jobs, and ListJobs latency for BASIC and FULL pages at that size.
//
// Usage: job_scale_bench --server HOST:PORT --pid XRLD_PID --csv DATASET.csv [--jobs N]
// The jobs are 1-episode evaluations of a depth-1 tree distilled from the uploaded CSV (each
// finishes in about a millisecond of compute, so the figures measure the job layer), and Explain
// latency (with counterfactuals) over 10,000 calls. Prints one "key value" line per figure.
#include <grpcpp/grpcpp.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "xrl/v1/artifacts.grpc.pb.h"
#include "xrl/v1/jobs.grpc.pb.h"

namespace {

using Clock = std::chrono::steady_clock;

// VmRSS of the process, KiB.
long RssKib(int pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("VmRSS:", 0) == 0) return std::stol(line.substr(6));
  }
  return -1;
}

[[noreturn]] void Die(const std::string& what, const grpc::Status& s) {
  std::cerr << what << ": " << s.error_message() << "\n";
  std::exit(1);
}

xrl::v1::Job Wait(xrl::v1::JobService::Stub& jobs, const std::string& id) {
  grpc::ClientContext ctx;
  xrl::v1::WatchJobRequest request;
  request.set_id(id);
  std::unique_ptr<grpc::ClientReader<xrl::v1::Job>> reader = jobs.WatchJob(&ctx, request);
  xrl::v1::Job job, last;
  while (reader->Read(&job)) last = job;
  if (grpc::Status s = reader->Finish(); !s.ok()) Die("watch", s);
  if (last.state() != xrl::v1::SUCCEEDED) {
    std::cerr << "job " << id << " ended " << xrl::v1::JobState_Name(last.state()) << ": "
              << last.error().message() << "\n";
    std::exit(1);
  }
  return last;
}

std::string Submit(xrl::v1::JobService::Stub& jobs, const xrl::v1::JobSpec& spec) {
  for (int attempt = 0;; ++attempt) {
    grpc::ClientContext ctx;
    xrl::v1::SubmitJobRequest request;
    *request.mutable_spec() = spec;
    xrl::v1::Job job;
    grpc::Status s = jobs.SubmitJob(&ctx, request, &job);
    if (s.ok()) return job.id();
    if (s.error_code() != grpc::StatusCode::RESOURCE_EXHAUSTED || attempt > 10000) Die("submit", s);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));  // queue full: let it drain
  }
}

// Submits `n` evaluations and waits for the last; jobs run in submission order.
void RunEvaluations(xrl::v1::JobService::Stub& jobs, const std::string& policy, int n) {
  xrl::v1::JobSpec spec;
  spec.mutable_evaluate()->set_policy(policy);
  spec.mutable_evaluate()->set_episodes(1);
  std::string last;
  for (int i = 0; i < n; ++i) last = Submit(jobs, spec);
  if (!last.empty()) Wait(jobs, last);
}

// Median milliseconds of `reps` ListJobs calls.
double ListMs(xrl::v1::JobService::Stub& jobs, xrl::v1::JobView view, int page_size,
              const std::string& token, int reps, int* count) {
  std::vector<double> ms;
  for (int r = 0; r < reps; ++r) {
    grpc::ClientContext ctx;
    xrl::v1::ListJobsRequest request;
    request.set_view(view);
    request.set_page_size(page_size);
    request.set_page_token(token);
    xrl::v1::ListJobsResponse response;
    const auto start = Clock::now();
    if (grpc::Status s = jobs.ListJobs(&ctx, request, &response); !s.ok()) Die("list", s);
    ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - start).count());
    *count = response.jobs_size();
  }
  std::sort(ms.begin(), ms.end());
  return ms[ms.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  std::string server, csv_path;
  int pid = 0, n = 10000;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string flag = argv[i];
    if (flag == "--server") server = argv[i + 1];
    if (flag == "--pid") pid = std::stoi(argv[i + 1]);
    if (flag == "--csv") csv_path = argv[i + 1];
    if (flag == "--jobs") n = std::stoi(argv[i + 1]);
  }
  if (server.empty() || pid == 0 || csv_path.empty() || n < 20) {
    std::cerr << "usage: job_scale_bench --server HOST:PORT --pid PID --csv FILE [--jobs N>=20]\n";
    return 2;
  }
  grpc::ChannelArguments args;
  args.SetMaxReceiveMessageSize(64 << 20);
  auto channel = grpc::CreateCustomChannel(server, grpc::InsecureChannelCredentials(), args);
  auto jobs = xrl::v1::JobService::NewStub(channel);
  auto artifacts = xrl::v1::ArtifactService::NewStub(channel);

  std::stringstream text;
  text << std::ifstream(csv_path).rdbuf();
  xrl::v1::Job upload;
  {
    grpc::ClientContext ctx;
    auto writer = artifacts->UploadDataset(&ctx, &upload);
    xrl::v1::UploadDatasetChunk chunk;
    chunk.set_env_id("CartPole-v1");
    chunk.set_data(text.str());
    writer->Write(chunk);
    writer->WritesDone();
    if (grpc::Status s = writer->Finish(); !s.ok()) Die("upload", s);
  }
  xrl::v1::JobSpec distill;
  distill.mutable_distill()->set_dataset(upload.id());
  distill.mutable_distill()->set_student(xrl::v1::STUDENT_TREE);
  distill.mutable_distill()->mutable_tree()->set_max_depth(1);
  const std::string tree = Submit(*jobs, distill);
  Wait(*jobs, tree);

  // Counterfactual explanations through the server: Explain on the depth-1 tree and on a depth-3
  // one, 10,000 calls each over varied observations.
  xrl::v1::JobSpec deeper = distill;
  deeper.mutable_distill()->mutable_tree()->set_max_depth(3);
  const std::string tree3 = Submit(*jobs, deeper);
  Wait(*jobs, tree3);
  for (const std::string& id : {tree, tree3}) {
    std::vector<double> ms;
    for (int i = 0; i < 10000; ++i) {
      grpc::ClientContext ctx;
      xrl::v1::ExplainRequest request;
      request.set_id(id);
      for (int j = 0; j < 4; ++j)
        request.add_observation(0.01f * static_cast<float>((i * (j + 3)) % 41 - 20));
      xrl::v1::ExplainResponse response;
      const auto t0 = Clock::now();
      if (grpc::Status s = artifacts->Explain(&ctx, request, &response); !s.ok()) Die("explain", s);
      ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
      if (response.explanation().counterfactuals().empty()) {
        std::cerr << "explain returned no counterfactuals\n";
        return 1;
      }
    }
    std::sort(ms.begin(), ms.end());
    std::printf("explain_%s_p50_ms %.3f\n", id == tree ? "depth1" : "depth3", ms[ms.size() / 2]);
    std::printf("explain_%s_p99_ms %.3f\n", id == tree ? "depth1" : "depth3",
                ms[ms.size() * 99 / 100]);
  }
  RunEvaluations(*jobs, tree, 10 - 3);  // with the upload and the two distills: 10 jobs
  std::this_thread::sleep_for(std::chrono::seconds(2));
  const long rss_10 = RssKib(pid);
  const auto start = Clock::now();
  RunEvaluations(*jobs, tree, n - 10);
  const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
  std::this_thread::sleep_for(std::chrono::seconds(2));
  const long rss_n = RssKib(pid);
  std::printf("jobs %d\n", n);
  std::printf("rss_kib_after_10 %ld\n", rss_10);
  std::printf("rss_kib_after_%d %ld\n", n, rss_n);
  std::printf("jobs_per_second %.1f\n", (n - 10) / seconds);
  int count = 0;
  const std::string middle = std::to_string(n / 2);
  for (auto [view, name] :
       {std::pair{xrl::v1::JOB_VIEW_BASIC, "basic"}, std::pair{xrl::v1::JOB_VIEW_FULL, "full"}}) {
    for (int size : {100, 1000}) {
      const double first = ListMs(*jobs, view, size, "", 21, &count);
      std::printf("list_%s_page%d_first_ms %.2f (%d jobs)\n", name, size, first, count);
      const double mid = ListMs(*jobs, view, size, middle, 21, &count);
      std::printf("list_%s_page%d_middle_ms %.2f (%d jobs)\n", name, size, mid, count);
    }
  }
  // A filtered page that has to skip most rows: the upload is the only job of its kind.
  xrl::v1::ListJobsRequest request;
  request.set_kind("upload");
  const auto t = Clock::now();
  grpc::ClientContext ctx;
  xrl::v1::ListJobsResponse response;
  if (grpc::Status s = jobs->ListJobs(&ctx, request, &response); !s.ok()) Die("list", s);
  std::printf("list_kind_filter_ms %.2f (%d jobs)\n",
              std::chrono::duration<double, std::milli>(Clock::now() - t).count(),
              response.jobs_size());
  return 0;
}
