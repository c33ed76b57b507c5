// Pipeline jobs: the paper's whole experiment for one or more environments, run as child jobs
// (train -> collect and the teacher's evaluation -> one distill per student -> its evaluation),
// then the report, stored as the pipeline's artifact
// ({"format": "xrl.report_bundle", "version": 1, "files": [{"path", "base64"}]}).
//
// Student agents are named "tree-d<k>" and "logreg" (bc), "dagger-tree-d<k>", "dagger-logreg",
// "viper-tree-d<k>", "tune-tree-d<k>" (return-tuned). A continuous-action environment (Pendulum-v1,
// MountainCarContinuous-v0) gets regression trees under the same names and, where a discrete one
// gets a logistic regression, the linear student "linear" / "dagger-linear" (STUDENT_LINEAR);
// METHOD_TUNE is refused for it (see Validate), so a mixed pipeline has no tuned trees; VIPER
// weights its states by the Q gap over candidate actions (continuous_dagger.h). Children are tagged
// with the pipeline as parent. A pipeline that runs again after a restart reuses the children it
// already submitted (same kind and normalised spec) instead of starting over; one failed child
// fails the pipeline and cancels the rest; cancelling the pipeline cancels them. An environment
// whose teacher the spec names (PipelineSpec.teachers: an imported ONNX teacher or an earlier
// train job) has no train child: its collect and teacher evaluation read that job.
#include <google/protobuf/util/message_differencer.h>

#include <algorithm>
#include <map>
#include <set>
#include <thread>

#include "absl/strings/str_cat.h"
#include "core/data/collector.h"
#include "core/envs/registry.h"
#include "core/eval/evaluate.h"
#include "core/export/report_exports.h"
#include "core/report/agent_selection.h"
#include "core/report/policy_map.h"
#include "core/report/report_input.h"
#include "core/rl/gaussian_ppo_config.h"
#include "core/rl/ppo_config.h"
#include "core/students/cart.h"
#include "core/students/linear_regression.h"
#include "core/students/tree.h"
#include "core/util/base64.h"
#include "server/jobs/child_jobs.h"
#include "server/jobs/common.h"
#include "server/jobs/job_kinds.h"
#include "server/proto_convert.h"

namespace xrl::server::jobs {
namespace {

using google::protobuf::util::MessageDifferencer;

// The depths a pipeline distils when its spec names none.
constexpr int kDefaultDepths[] = {1, 2, 3, 4};

absl::Status FieldError(const std::string& field, const std::string& what) {
  return absl::InvalidArgumentError(absl::StrCat(field, ": ", what));
}

// The teacher's PPO settings for `env_id` (the Gaussian preset's shared part for a
// continuous-action environment), or NotFound naming the known environments.
absl::StatusOr<rl::PpoConfig> TeacherPreset(const std::string& env_id) {
  if (IsContinuousEnv(env_id)) {
    absl::StatusOr<rl::GaussianPpoConfig> c = rl::GaussianPpoPreset(env_id);
    if (!c.ok()) return c.status();
    return c->ppo;
  }
  return rl::PpoPreset(env_id);
}

// The given teachers (PipelineSpec.teachers) by environment; each a SUCCEEDED train or import
// job, at most one per environment. Errors name pipeline.teachers.
absl::StatusOr<std::map<std::string, std::string>> ReadGivenTeachers(const v1::PipelineSpec& in,
                                                                     const JobLookup& lookup) {
  std::map<std::string, std::string> given;  // env id -> teacher job id
  for (const std::string& id : in.teachers()) {
    absl::StatusOr<JobRecord> teacher = Reference(lookup, "pipeline.teachers", id, kTeacherKinds);
    if (!teacher.ok()) return teacher.status();
    const std::string env = TeacherEnvId(*teacher);
    if (auto [it, inserted] = given.emplace(env, id); !inserted) {
      return FieldError("pipeline.teachers", it->second == id
                                                 ? absl::StrCat("job ", id, " is listed twice")
                                                 : absl::StrCat("jobs ", it->second, " and ", id,
                                                                " are both teachers of ", env,
                                                                "; at most one per environment"));
    }
  }
  return given;
}

absl::StatusOr<ValidatedSpec> Validate(const v1::JobSpec& spec, const JobLookup& lookup) {
  const v1::PipelineSpec& in = spec.pipeline();
  ValidatedSpec out;
  v1::PipelineSpec* p = out.spec.mutable_pipeline();
  *p = in;
  absl::StatusOr<std::map<std::string, std::string>> given = ReadGivenTeachers(in, lookup);
  if (!given.ok()) return given.status();
  if (in.env_ids().empty()) {
    // The teachers' environments, in the order the teachers are listed.
    for (const std::string& id : in.teachers()) {
      for (const auto& [env, teacher] : *given) {
        if (teacher == id) p->add_env_ids(env);
      }
    }
  }
  if (p->env_ids().empty()) {
    return FieldError("pipeline.env_ids",
                      "required: a non-empty list of environment ids (or pipeline.teachers)");
  }
  std::set<std::string> envs;
  std::vector<std::string> continuous;  // the continuous-action environments listed
  for (const std::string& env : p->env_ids()) {
    absl::StatusOr<rl::PpoConfig> preset = TeacherPreset(env);
    if (!preset.ok()) {
      return FieldError("pipeline.env_ids", std::string(preset.status().message()));
    }
    if (!envs.insert(env).second) {
      return FieldError("pipeline.env_ids", absl::StrCat("'", env, "' is listed twice"));
    }
    if (IsContinuousEnv(env)) continuous.push_back(env);
    if (in.has_timesteps()) {
      preset->total_timesteps = in.timesteps();
      if (absl::Status s = preset->Validate(); !s.ok()) {
        return FieldPath("pipeline", s,
                         [](const std::string&) { return std::string("timesteps"); });
      }
    }
  }
  for (const auto& [env, id] : *given) {
    if (!envs.contains(env)) {
      return FieldError("pipeline.teachers", absl::StrCat("job ", id, " is a teacher for ", env,
                                                          ", which is not in pipeline.env_ids"));
    }
    out.refs.push_back(id);
  }
  data::CollectConfig collect;
  if (in.has_steps()) collect.steps = in.steps();
  if (absl::Status s = collect.Validate(); !s.ok()) return FieldPath("pipeline", s);
  p->set_steps(collect.steps);
  eval::EvalConfig evaluate;
  if (in.has_episodes()) evaluate.episodes = in.episodes();
  if (absl::Status s = evaluate.Validate(); !s.ok()) return FieldPath("pipeline", s);
  p->set_episodes(evaluate.episodes);
  if (in.depths().empty()) {
    for (int d : kDefaultDepths) p->add_depths(d);
  }
  std::set<int> depths;
  for (int d : p->depths()) {
    students::CartOptions tree;
    tree.max_depth = d;
    if (absl::Status s = tree.Validate(); !s.ok()) {
      return FieldPath("pipeline", s, [](const std::string&) { return std::string("depths"); });
    }
    if (!depths.insert(d).second) {
      return FieldError("pipeline.depths", absl::StrCat(d, " is listed twice"));
    }
  }
  p->clear_methods();
  std::set<int> methods;
  for (int m : in.methods()) {
    if (!v1::Method_IsValid(m)) {
      return FieldError("pipeline.methods", absl::StrCat("unknown value ", m));
    }
    const v1::Method method = m == v1::METHOD_UNSPECIFIED ? v1::METHOD_BC : v1::Method(m);
    if (!methods.insert(method).second) {
      return FieldError("pipeline.methods",
                        absl::StrCat(v1::Method_Name(method), " is listed twice"));
    }
    // Continuous distill jobs fit by behaviour cloning, DAgger or VIPER (distill.cc).
    if (!continuous.empty() && method == v1::METHOD_TUNE) {
      return FieldError(
          "pipeline.methods",
          absl::StrCat(v1::Method_Name(method), " does not apply to continuous-action environment ",
                       continuous.front(),
                       " in pipeline.env_ids: return tuning searches classification trees' leaf "
                       "actions; continuous environments take METHOD_BC, METHOD_DAGGER and "
                       "METHOD_VIPER (run tuning in a pipeline of its own)"));
    }
    p->add_methods(method);
  }
  if (p->methods().empty()) p->add_methods(v1::METHOD_BC);
  if (methods.contains(v1::METHOD_TUNE)) {
    const tune::TuneOptions tune = TuneOptionsFrom(in.tune());
    if (absl::Status s = tune.Validate(); !s.ok()) return FieldPath("pipeline.tune", s);
    *p->mutable_tune() = ToProto(tune);
  } else if (in.has_tune()) {
    return FieldError("pipeline.tune", "only with METHOD_TUNE in pipeline.methods");
  }
  if (!v1::QEstimator_IsValid(in.q_estimator())) {
    return FieldError("pipeline.q_estimator", absl::StrCat("unknown value ", in.q_estimator()));
  }
  if (in.q_estimator() != v1::Q_ESTIMATOR_UNSPECIFIED) {
    if (!methods.contains(v1::METHOD_VIPER)) {
      return FieldError("pipeline.q_estimator", "only with METHOD_VIPER in pipeline.methods");
    }
    p->set_q_estimator(in.q_estimator());
  }
  // A VIPER child on an imported teacher (no critic) would be refused when it is submitted:
  // refuse the pipeline now instead.
  if (methods.contains(v1::METHOD_VIPER) && in.q_estimator() != v1::Q_ESTIMATOR_ROLLOUT) {
    for (const std::string& id : in.teachers()) {
      absl::StatusOr<JobRecord> teacher = lookup(id);
      if (teacher.ok() && teacher->kind == JobKindId::kImport) {
        return FieldError("pipeline.q_estimator",
                          absl::StrCat("VIPER's critic estimator needs a teacher with a value "
                                       "function; the imported teacher ",
                                       id,
                                       " in pipeline.teachers has none: use "
                                       "Q_ESTIMATOR_ROLLOUT"));
      }
    }
  }
  p->set_logreg(in.has_logreg() ? in.logreg() : true);
  if (in.command().size() > 1000) {
    return FieldError("pipeline.command",
                      absl::StrCat("is ", in.command().size(), " characters; at most 1000"));
  }
  return out;
}

// A student agent: the method that distils it, the student kind and (trees) the max depth.
struct StudentPlan {
  std::string name;  // "tree-d3", "dagger-tree-d3", "logreg", "dagger-logreg", ...
  v1::Method method;
  v1::Student student;
  int max_depth = 0;
};

// A student's label; TeacherLabel for the teacher.
std::string AgentLabel(const std::string& agent, v1::Method method) {
  const std::string prefix = method == v1::METHOD_DAGGER  ? "DAgger "
                             : method == v1::METHOD_VIPER ? "VIPER "
                             : method == v1::METHOD_TUNE  ? "tuned "
                                                          : "";
  if (agent.ends_with("logreg")) return absl::StrCat(prefix, "logistic regression");
  if (agent.ends_with("linear")) return absl::StrCat(prefix, "linear regression");
  return absl::StrCat(prefix, "tree d", agent.substr(agent.rfind('d') + 1));
}

// The teacher agent's label: how its job (a train or import job) made it.
std::string TeacherLabel(const JobRecord& teacher) {
  return teacher.kind == JobKindId::kImport ? "imported teacher" : "PPO teacher";
}

// A child's role in the pipeline: "<env>/<kind>[/<agent>]".
std::string Role(const std::string& env, const std::string& kind, const std::string& agent) {
  return absl::StrCat(env, "/", kind, agent.empty() ? "" : "/", agent);
}

// The student agents of each environment.
using StudentPlans = std::map<std::string, std::vector<StudentPlan>>;

// The teachers a pipeline's spec names (PipelineSpec.teachers), by environment: their jobs as
// read when the run starts.
using GivenTeachers = std::map<std::string, JobRecord>;

// REPORT INPUTS: the agents' results, read from the succeeded children's results, and the
// students' models, read back from their artifacts. Reads only: nothing is submitted here.
class ReportInputs {
 public:
  // All four must outlive this.
  ReportInputs(const ArtifactStore* artifacts, const ChildJobs& children,
               const StudentPlans& students, const GivenTeachers& given)
      : artifacts_(artifacts), children_(children), students_(students), given_(given) {}

  // The teacher of `env`: the given one, or the train child once it has succeeded (else null).
  const JobRecord* Teacher(const std::string& env) const {
    if (auto it = given_.find(env); it != given_.end()) return &it->second;
    return children_.Succeeded(Role(env, "train", "teacher"));
  }

  // The teacher (null) and then every student of `env`, in plan order.
  std::vector<const StudentPlan*> Agents(const std::string& env) const {
    std::vector<const StudentPlan*> agents = {nullptr};  // the teacher
    for (const StudentPlan& p : students_.at(env)) agents.push_back(&p);
    return agents;
  }

  // The agent's result (`plan` null: the teacher) once its evaluation has succeeded.
  std::optional<report::AgentResult> Agent(const std::string& env, const StudentPlan* plan) const {
    const std::string agent = plan == nullptr ? "teacher" : plan->name;
    const JobRecord* eval = children_.Succeeded(Role(env, "evaluate", agent));
    const JobRecord* model =
        plan == nullptr ? Teacher(env) : children_.Succeeded(Role(env, "distill", agent));
    if (eval == nullptr || model == nullptr) return std::nullopt;
    report::AgentResult a;
    a.name = agent;
    a.method = plan == nullptr ? "" : MethodName(plan->method);
    a.label = plan == nullptr ? TeacherLabel(*model) : AgentLabel(agent, plan->method);
    a.model_job = model->id;
    a.evaluate_job = eval->id;
    const v1::EvaluateResult& r = eval->result.evaluate();
    a.episodes = r.episodes();
    a.mean_return = r.mean_return();
    a.std_return = r.std_return();
    a.min_return = r.min_return();
    a.max_return = r.max_return();
    if (r.has_fidelity()) a.fidelity = r.fidelity();
    if (r.has_action_mae()) a.action_mae = r.action_mae();
    if (r.has_action_r_squared()) a.action_r_squared = r.action_r_squared();
    if (plan == nullptr) {
      // An imported teacher was not fitted here: 0.
      if (model->kind == JobKindId::kTrain) a.fit_seconds = model->result.train().wall_seconds();
    } else {
      const v1::DistillResult& m = model->result.distill();
      a.fit_seconds = m.fit_seconds();
      if (m.has_train_mae()) {  // a continuous-action student: no agreement rate
        a.train_mae = m.train_mae();
        if (m.has_train_r_squared()) a.train_r_squared = m.train_r_squared();
      } else {
        a.train_accuracy = m.train_accuracy();
      }
      if (m.has_tune()) a.search_return = m.tune().search_return();
      if (m.has_tree()) {
        a.n_leaves = m.tree().n_leaves();
        a.depth = m.tree().depth();
        a.max_depth = plan->max_depth;
      }
    }
    return a;
  }

  // The environment's results with its students' models and its policy maps. Precondition:
  // every child of `env` has succeeded.
  absl::StatusOr<report::EnvResults> EnvResultsOf(const std::string& env) const {
    report::EnvResults e;
    e.env_id = env;
    const JobRecord* teacher = Teacher(env);
    if (teacher->kind == JobKindId::kTrain) {
      e.teacher_timesteps = teacher->result.train().timesteps();
    }
    if (given_.contains(env)) {
      e.teacher_source = absl::StrCat(
          teacher->kind == JobKindId::kImport ? "imported (ONNX) as job " : "trained by job ",
          teacher->id, ", given to this pipeline",
          teacher->kind == JobKindId::kTrain
              ? absl::StrCat(" (", e.teacher_timesteps, " environment steps)")
              : "");
    }
    e.dataset_rows = children_.Succeeded(Role(env, "collect", ""))->result.collect().rows();
    for (const StudentPlan* plan : Agents(env)) {
      std::optional<report::AgentResult> a = Agent(env, plan);
      if (!a.has_value()) return absl::InternalError(absl::StrCat(env, ": an agent is missing"));
      e.agents.push_back(*std::move(a));
      if (plan == nullptr) continue;
      if (absl::Status s = AddModel(*plan, e.agents.back().model_job, e); !s.ok()) return s;
    }
    if (absl::Status s = AddPolicyMaps(e); !s.ok()) return s;
    return e;
  }

 private:
  // The student's model (job `model_id`'s artifact) into e's trees, regression trees, logistic
  // regression or linear student; a tuned tree's start and figures too.
  absl::Status AddModel(const StudentPlan& plan, const std::string& model_id,
                        report::EnvResults& e) const {
    absl::StatusOr<nlohmann::json> saved = artifacts_->Read(model_id);
    if (!saved.ok()) return saved.status();
    const std::string where = absl::StrCat("artifact of job ", model_id);
    if (IsContinuousEnv(e.env_id)) {
      if (plan.student == v1::STUDENT_TREE) {
        absl::StatusOr<students::RegressionTree> tree = students::RegressionTree::FromJson(*saved);
        if (!tree.ok()) return Prefixed(where, tree.status());
        e.regression_trees.emplace(plan.name, *std::move(tree));
      } else if (plan.name == "linear") {
        absl::StatusOr<students::LinearStudent> model = students::LinearStudent::FromJson(*saved);
        if (!model.ok()) return Prefixed(where, model.status());
        e.linear = *std::move(model);
      }
    } else if (plan.student == v1::STUDENT_TREE) {
      absl::StatusOr<students::DecisionTree> tree = students::DecisionTree::FromJson(*saved);
      if (!tree.ok()) return Prefixed(where, tree.status());
      e.trees.emplace(plan.name, *std::move(tree));
      const v1::DistillResult& distill =
          children_.Succeeded(Role(e.env_id, "distill", plan.name))->result.distill();
      if (plan.method == v1::METHOD_TUNE && distill.has_tune()) {
        absl::StatusOr<students::DecisionTree> start = TreeFromProto(distill.tune().start_tree());
        if (!start.ok()) return Prefixed(absl::StrCat("job ", model_id), start.status());
        e.tune_starts.emplace(plan.name, *std::move(start));
        const v1::TuneFigures& figures = distill.tune();
        if (!figures.start().empty() && figures.start() != "imitation") {
          e.tune_start_kinds.emplace(plan.name, figures.start());
        }
        e.tune_start_search_returns.emplace(plan.name, figures.start_search_return());
      }
    } else if (plan.name == "logreg") {
      absl::StatusOr<students::LogisticRegression> model =
          students::LogisticRegression::FromJson(*saved);
      if (!model.ok()) return Prefixed(where, model.status());
      e.logreg = *std::move(model);
    }
    return absl::OkStatus();
  }

  // The environment's policy maps (report::HasPolicyMap), one per tree method: the teacher and
  // that method's trees. `e` holds the trees.
  absl::Status AddPolicyMaps(report::EnvResults& e) const {
    if (!report::HasPolicyMap(e.env_id)) return absl::OkStatus();
    const std::string& teacher_id = Teacher(e.env_id)->id;
    std::unique_ptr<rl::Policy> discrete;
    std::unique_ptr<rl::ContinuousPolicy> continuous;
    if (IsContinuousEnv(e.env_id)) {
      absl::StatusOr<std::unique_ptr<rl::ContinuousPolicy>> p =
          LoadPolicy<rl::Box>(*artifacts_, teacher_id);
      if (!p.ok()) return p.status();
      continuous = *std::move(p);
    } else {
      absl::StatusOr<std::unique_ptr<rl::Policy>> p = LoadPolicy(*artifacts_, teacher_id);
      if (!p.ok()) return p.status();
      discrete = *std::move(p);
    }
    using Act = std::function<double(std::span<const float>)>;
    auto continuous_act = [](const rl::ContinuousPolicy* p) -> Act {
      return [p](std::span<const float> obs) {
        std::vector<float> action(p->action_dim());
        p->Act(obs, action);
        return static_cast<double>(action[0]);
      };
    };
    auto discrete_act = [](const rl::Policy* p) -> Act {
      return [p](std::span<const float> obs) { return static_cast<double>(p->Act(obs)); };
    };
    const report::AgentResult* teacher = e.Find("teacher");
    for (const std::string& method : report::TreeMethods(e)) {
      std::vector<report::MapAgent> agents;
      agents.push_back(
          {"teacher", teacher == nullptr ? "PPO teacher" : teacher->label,
           continuous ? continuous_act(continuous.get()) : discrete_act(discrete.get()), nullptr});
      for (const report::AgentResult* a : report::TreesOf(e, method)) {
        if (auto t = e.regression_trees.find(a->name); t != e.regression_trees.end()) {
          agents.push_back({a->name, a->label, continuous_act(&t->second), &t->second.nodes()});
        } else if (auto d = e.trees.find(a->name); d != e.trees.end()) {
          agents.push_back({a->name, a->label, discrete_act(&d->second), &d->second.nodes()});
        }
      }
      absl::StatusOr<report::PolicyMap> map = report::ComputePolicyMap(e.env_id, agents);
      if (!map.ok()) return Prefixed(absl::StrCat(e.env_id, " policy map"), map.status());
      e.policy_maps.emplace(method, *std::move(map));
    }
    return absl::OkStatus();
  }

  const ArtifactStore* const artifacts_;
  const ChildJobs& children_;
  const StudentPlans& students_;
  const GivenTeachers& given_;
};

// Runs one pipeline job: a loop that submits each child once its inputs have succeeded
// (ChildJobs, child_jobs.h), until every evaluation is done, then builds the report from the
// children's results (ReportInputs).
class PipelineRun {
 public:
  PipelineRun(JobManager* jobs, const ArtifactStore* artifacts,
              const report::ReportOptions& report_options, const JobRecord& job,
              JobContext& context)
      : report_options_(report_options),
        job_(job),
        spec_(job.spec.pipeline()),
        context_(context),
        start_(std::chrono::steady_clock::now()),
        students_(PlanStudents(spec_)),
        children_(jobs, job),
        inputs_(artifacts, children_, students_, given_),
        jobs_(jobs) {}

  absl::StatusOr<JobOutput> Run() {
    if (absl::Status s = children_.LoadPrevious(); !s.ok()) return s;
    if (absl::Status s = LoadGivenTeachers(); !s.ok()) return s;
    // Longest trainings first, so the short ones fill in beside them.
    std::vector<std::string> order(spec_.env_ids().begin(), spec_.env_ids().end());
    std::stable_sort(order.begin(), order.end(), [](const std::string& a, const std::string& b) {
      return PresetSteps(a) > PresetSteps(b);
    });
    int planned = 0;
    for (const auto& [env, students] : students_) {
      // train (unless given), collect, the teacher's evaluation, each student's distill and
      // evaluation.
      planned += (given_.contains(env) ? 2 : 3) + 2 * static_cast<int>(students.size());
    }
    int64_t seen = jobs_->ChangeCount();
    while (true) {
      if (context_.cancel.cancelled()) {
        children_.CancelUnfinished();
        return absl::CancelledError("pipeline cancelled");
      }
      absl::Status s = children_.Refresh();
      for (size_t i = 0; s.ok() && i < order.size(); ++i) s = Advance(order[i]);
      if (!s.ok()) {
        children_.CancelUnfinished();
        return s;
      }
      const int done = children_.succeeded();
      // Reporting is a change too: only report news, or the wait below would wake at once.
      v1::JobMetrics metrics = Metrics();
      if (!MessageDifferencer::Equals(metrics, reported_)) {
        context_.report(static_cast<double>(done) / (planned + 1), metrics);
        reported_ = std::move(metrics);
      }
      if (done == planned) break;
      seen = jobs_->WaitForAnyChange(seen, std::chrono::milliseconds(250));
      // Progress reports change jobs many times a second; look at most every 20 ms.
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return Finish();
  }

 private:
  // The student agents of every environment of `spec`.
  static StudentPlans PlanStudents(const v1::PipelineSpec& spec) {
    StudentPlans plans;
    for (const std::string& env : spec.env_ids()) {
      const bool continuous = IsContinuousEnv(env);
      std::vector<StudentPlan>& students = plans[env];
      for (int m : spec.methods()) {
        const v1::Method method = v1::Method(m);
        const std::string prefix = method == v1::METHOD_BC ? "" : MethodName(method) + "-";
        for (int d : spec.depths()) {
          students.push_back({absl::StrCat(prefix, "tree-d", d), method, v1::STUDENT_TREE, d});
        }
        // The linear model by behaviour cloning (the paper's) and by DAgger: a logistic
        // regression, or least squares for continuous actions.
        if (spec.logreg() && (method == v1::METHOD_BC || method == v1::METHOD_DAGGER)) {
          students.push_back(continuous
                                 ? StudentPlan{prefix + "linear", method, v1::STUDENT_LINEAR, 0}
                                 : StudentPlan{prefix + "logreg", method, v1::STUDENT_LOGREG, 0});
        }
      }
    }
    return plans;
  }

  // The jobs spec_.teachers names, by environment. Validation found them SUCCEEDED, and a job
  // referred to cannot be deleted; one gone or not succeeded now is FAILED_PRECONDITION.
  absl::Status LoadGivenTeachers() {
    for (const std::string& id : spec_.teachers()) {
      absl::StatusOr<JobRecord> teacher = jobs_->Get(id, /*full=*/true);
      if (!teacher.ok())
        return Prefixed(absl::StrCat("pipeline.teachers: job ", id), teacher.status());
      if (teacher->state != v1::SUCCEEDED) {
        return absl::FailedPreconditionError(
            absl::StrCat("pipeline.teachers: job ", id, " is ", JobStateName(teacher->state)));
      }
      const std::string env = TeacherEnvId(*teacher);
      given_.emplace(env, *std::move(teacher));
    }
    return absl::OkStatus();
  }

  static int64_t PresetSteps(const std::string& env_id) {
    absl::StatusOr<rl::PpoConfig> c = TeacherPreset(env_id);
    return c.ok() ? c->total_timesteps : 0;
  }

  absl::Status Ensure(const std::string& env, const std::string& kind, const std::string& agent,
                      const v1::JobSpec& spec) {
    return children_.Ensure(Role(env, kind, agent), kind, spec);
  }

  // Submits the children of `env` whose inputs have succeeded: train -> collect and the
  // teacher's evaluation -> each student's distill -> its evaluation.
  absl::Status Advance(const std::string& env) {
    if (!given_.contains(env)) {
      v1::JobSpec train;
      train.mutable_train()->set_env_id(env);
      train.mutable_train()->set_seed(spec_.seed());
      if (spec_.has_timesteps()) train.mutable_train()->set_timesteps(spec_.timesteps());
      if (absl::Status s = Ensure(env, "train", "teacher", train); !s.ok()) return s;
    }
    const JobRecord* teacher = inputs_.Teacher(env);
    if (teacher == nullptr) return absl::OkStatus();
    v1::JobSpec collect;
    collect.mutable_collect()->set_teacher(teacher->id);
    collect.mutable_collect()->set_steps(spec_.steps());
    if (absl::Status s = Ensure(env, "collect", "", collect); !s.ok()) return s;
    if (absl::Status s = Ensure(env, "evaluate", "teacher", EvaluateSpec(teacher->id)); !s.ok()) {
      return s;
    }
    const JobRecord* dataset = children_.Succeeded(Role(env, "collect", ""));
    if (dataset == nullptr) return absl::OkStatus();
    for (const StudentPlan& plan : students_.at(env)) {
      v1::JobSpec distill;
      v1::DistillSpec* d = distill.mutable_distill();
      d->set_dataset(dataset->id);
      d->set_student(plan.student);
      d->set_method(plan.method);
      if (plan.student == v1::STUDENT_TREE) d->mutable_tree()->set_max_depth(plan.max_depth);
      if (plan.method == v1::METHOD_TUNE) *d->mutable_tune() = spec_.tune();
      if (plan.method == v1::METHOD_VIPER && spec_.q_estimator() != v1::Q_ESTIMATOR_UNSPECIFIED) {
        d->mutable_dagger()->set_q_estimator(spec_.q_estimator());
      }
      if (absl::Status s = Ensure(env, "distill", plan.name, distill); !s.ok()) return s;
      const JobRecord* model = children_.Succeeded(Role(env, "distill", plan.name));
      if (model == nullptr) continue;
      if (absl::Status s = Ensure(env, "evaluate", plan.name, EvaluateSpec(model->id)); !s.ok()) {
        return s;
      }
    }
    return absl::OkStatus();
  }

  v1::JobSpec EvaluateSpec(const std::string& policy) const {
    v1::JobSpec spec;
    spec.mutable_evaluate()->set_policy(policy);
    spec.mutable_evaluate()->set_episodes(spec_.episodes());
    return spec;
  }

  // The children and every agent whose evaluation has succeeded so far.
  v1::JobMetrics Metrics() const {
    v1::JobMetrics metrics;
    v1::PipelineMetrics* p = metrics.mutable_pipeline();
    children_.AddTo(p->mutable_children());
    for (const std::string& env : spec_.env_ids()) {
      for (const StudentPlan* plan : inputs_.Agents(env)) {
        if (std::optional<report::AgentResult> a = inputs_.Agent(env, plan)) {
          *p->add_agents() = ToProto(*a, env);
        }
      }
    }
    return metrics;
  }

  // The report bundle of every environment's results, and the pipeline's result.
  absl::StatusOr<JobOutput> Finish() {
    report::ReportInput input;
    input.command =
        spec_.command().empty() ? absl::StrCat("pipeline job ", job_.id) : spec_.command();
    input.seed = spec_.seed();
    for (const std::string& env : spec_.env_ids()) {
      absl::StatusOr<report::EnvResults> e = inputs_.EnvResultsOf(env);
      if (!e.ok()) return e.status();
      input.envs.push_back(*std::move(e));
    }
    input.wall_seconds = SecondsSince(start_);
    report::ReportOptions options = report_options_;
    options.cancel = &context_.cancel;
    absl::StatusOr<std::vector<report::ReportFile>> files = report::BuildReport(input, options);
    if (!files.ok()) return files.status();
    // The deployable students (rules/<env>-<agent>.onnx and .c) go beside their rules.
    absl::StatusOr<std::vector<report::ReportFile>> exported = exports::StudentExportFiles(input);
    if (!exported.ok()) return exported.status();
    files->insert(files->end(), exported->begin(), exported->end());
    nlohmann::json bundle = {
        {"format", "xrl.report_bundle"}, {"version", 1}, {"files", nlohmann::json::array()}};
    JobOutput out;
    v1::PipelineResult* r = out.result.mutable_pipeline();
    for (const report::ReportFile& f : *files) {
      bundle["files"].push_back({{"path", f.path}, {"base64", util::Base64Encode(f.content)}});
      r->add_files(f.path);
    }
    out.artifact = bundle.dump();
    r->set_report(job_.id);
    for (const report::EnvResults& e : input.envs) {
      v1::PipelineEnvResult* env = r->add_envs();
      env->set_env_id(e.env_id);
      env->set_teacher_timesteps(e.teacher_timesteps);
      env->set_dataset_rows(e.dataset_rows);
      for (const report::AgentResult& a : e.agents) *env->add_agents() = ToProto(a, e.env_id);
    }
    r->set_wall_seconds(input.wall_seconds);
    children_.AddTo(r->mutable_children());
    return out;
  }

  const report::ReportOptions& report_options_;
  const JobRecord& job_;
  const v1::PipelineSpec& spec_;
  JobContext& context_;
  const std::chrono::steady_clock::time_point start_;
  const StudentPlans students_;
  GivenTeachers given_;  // filled by LoadGivenTeachers as Run starts
  ChildJobs children_;
  const ReportInputs inputs_;
  JobManager* const jobs_;
  v1::JobMetrics reported_;  // the metrics last reported
};

}  // namespace

JobKind PipelineKind(JobManager* jobs, const ArtifactStore* artifacts,
                     report::ReportOptions report_options) {
  return {.id = JobKindId::kPipeline,
          .coordinator = true,
          .validate = Validate,
          .run = [jobs, artifacts, report_options](const JobRecord& job, JobContext& context) {
            return PipelineRun(jobs, artifacts, report_options, job, context).Run();
          }};
}

}  // namespace xrl::server::jobs
