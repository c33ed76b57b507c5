#include "client/replay.h"

#include <optional>
#include <utility>
#include <variant>
#include <vector>

#include "absl/strings/str_cat.h"
#include "client/json_writer.h"
#include "client/proto_span.h"

namespace xrl::client {
namespace {

using nlohmann::json;

absl::Status FieldError(const std::string& field, const std::string& expected) {
  return absl::InvalidArgumentError(absl::StrCat("field '", field, "': expected ", expected));
}

absl::StatusOr<std::vector<double>> GetNumbers(const json& object, const std::string& field) {
  auto it = object.find(field);
  if (it == object.end()) return FieldError(field, "an array of numbers (missing)");
  if (!it->is_array()) return FieldError(field, "an array of numbers");
  std::vector<double> out;
  for (const json& v : *it) {
    if (!v.is_number()) return FieldError(field, "an array of numbers");
    out.push_back(v.get<double>());
  }
  return out;
}

// An integer (a discrete action) or an array of numbers (a continuous action: float32 values,
// written as their exact doubles in golden files). Whether the kind suits the environment is the
// server's to say.
absl::StatusOr<EnvAction> GetAction(const json& object, const std::string& field) {
  constexpr char kExpected[] = "an integer action or an array of float32 action values";
  auto it = object.find(field);
  if (it == object.end()) return FieldError(field, kExpected);
  if (it->is_array()) {
    std::vector<float> values;
    for (const json& v : *it) {
      if (!v.is_number()) return FieldError(field, kExpected);
      values.push_back(static_cast<float>(v.get<double>()));
    }
    return EnvAction(std::move(values));
  }
  if (!it->is_number_integer()) return FieldError(field, kExpected);
  const long long a = it->get<long long>();
  if (a < -1000000 || a > 1000000) return FieldError(field, "an action index");
  return EnvAction(static_cast<int>(a));
}

void WriteAction(JsonWriter& w, const EnvAction& action) {
  if (const int* index = std::get_if<int>(&action)) {
    w.Int(*index);
  } else {
    w.Floats(std::get<std::vector<float>>(action));
  }
}

absl::StatusOr<std::string> GetEnvId(const json& record) {
  auto it = record.find("env_id");
  if (it == record.end() || !it->is_string()) return FieldError("env_id", "a string");
  return it->get<std::string>();
}

// Compares the server's values with the record's expected ones, where the record has them.
class Checker {
 public:
  void Doubles(const json& expected_object, const char* field,
               const google::protobuf::RepeatedField<double>& got, const std::string& where) {
    auto it = expected_object.find(field);
    if (it == expected_object.end()) return;
    ++checked_;
    bool same = it->is_array() && it->size() == static_cast<size_t>(got.size());
    for (int i = 0; same && i < got.size(); ++i) {
      same = (*it)[i].is_number() && (*it)[i].get<double>() == got[i];
    }
    if (!same) Diverged(where, field);
  }
  // Golden observations are float32 values written as doubles: compare as float.
  void Floats(const json& expected_object, const char* field,
              const google::protobuf::RepeatedField<float>& got, const std::string& where) {
    auto it = expected_object.find(field);
    if (it == expected_object.end()) return;
    ++checked_;
    bool same = it->is_array() && it->size() == static_cast<size_t>(got.size());
    for (int i = 0; same && i < got.size(); ++i) {
      same = (*it)[i].is_number() && static_cast<float>((*it)[i].get<double>()) == got[i];
    }
    if (!same) Diverged(where, field);
  }
  void Number(const json& expected_object, const char* field, double got,
              const std::string& where) {
    auto it = expected_object.find(field);
    if (it == expected_object.end()) return;
    ++checked_;
    if (!it->is_number() || it->get<double>() != got) Diverged(where, field);
  }
  void Flag(const json& expected_object, const char* field, bool got, const std::string& where) {
    auto it = expected_object.find(field);
    if (it == expected_object.end()) return;
    ++checked_;
    if (!it->is_boolean() || it->get<bool>() != got) Diverged(where, field);
  }

  int checked() const { return checked_; }
  const std::string& first_divergence() const { return first_; }

 private:
  void Diverged(const std::string& where, const char* field) {
    if (first_.empty()) first_ = where.empty() ? field : absl::StrCat(where, ": ", field);
  }

  int checked_ = 0;
  std::string first_;
};

void WriteStep(JsonWriter& w, const v1::StepResponse& r, bool with_trunc) {
  w.Key("s_next").Doubles(AsSpan(r.state()));
  w.Key("obs").Floats(AsSpan(r.observation()));
  w.Key("r").Double(r.reward());
  w.Key("term").Bool(r.terminated());
  if (with_trunc) w.Key("trunc").Bool(r.truncated());
}

void CopyIdentity(const json& record, JsonWriter& w, const char* kind) {
  w.Key("kind").String(kind);
  for (const char* key : {"env_id", "tag"}) {
    if (auto it = record.find(key); it != record.end() && it->is_string()) {
      w.Key(key).String(it->get<std::string>());
    }
  }
  if (auto it = record.find("episode"); it != record.end() && it->is_number_integer()) {
    w.Key("episode").Int(it->get<long long>());
  }
}

absl::StatusOr<ReplayOutcome> ReplayTransition(EnvApi& env, const json& record) {
  absl::StatusOr<std::string> env_id = GetEnvId(record);
  if (!env_id.ok()) return env_id.status();
  absl::StatusOr<std::vector<double>> s = GetNumbers(record, "s");
  if (!s.ok()) return s.status();
  absl::StatusOr<EnvAction> a = GetAction(record, "a");
  if (!a.ok()) return a.status();
  bool already_terminated = false;
  if (auto it = record.find("already_terminated"); it != record.end()) {
    if (!it->is_boolean()) return FieldError("already_terminated", "true or false");
    already_terminated = it->get<bool>();
  }
  absl::StatusOr<v1::StepResponse> r = env.StepFromState(*env_id, *s, *a, already_terminated);
  if (!r.ok()) return r.status();

  Checker check;
  check.Doubles(record, "s_next", r->state(), "");
  check.Floats(record, "obs", r->observation(), "");
  check.Number(record, "r", r->reward(), "");
  check.Flag(record, "term", r->terminated(), "");

  JsonWriter w;
  w.BeginObject();
  CopyIdentity(record, w, "transition");
  WriteStep(w, *r, /*with_trunc=*/false);
  w.EndObject();
  return ReplayOutcome{w.str(), false, 1, check.checked(), check.first_divergence()};
}

absl::StatusOr<ReplayOutcome> ReplayEpisode(EnvApi& env, const json& record) {
  absl::StatusOr<std::string> env_id = GetEnvId(record);
  if (!env_id.ok()) return env_id.status();
  auto steps_it = record.find("steps");
  if (steps_it == record.end() || !steps_it->is_array()) {
    return FieldError("steps", "an array of steps");
  }
  const json& steps = *steps_it;
  std::vector<EnvAction> actions;
  for (size_t k = 0; k < steps.size(); ++k) {
    if (!steps[k].is_object()) return FieldError(absl::StrCat("steps[", k, "]"), "an object");
    absl::StatusOr<EnvAction> a = GetAction(steps[k], "a");
    if (!a.ok()) return FieldError(absl::StrCat("steps[", k, "].a"), "an action");
    actions.push_back(*std::move(a));
  }
  // Start from the seed when there is one (this also checks Gymnasium-compatible seeding), else
  // from the recorded initial state.
  std::optional<uint64_t> seed;
  std::vector<double> initial_state;
  if (auto it = record.find("reset_seed"); it != record.end() && !it->is_null()) {
    if (!it->is_number_unsigned()) return FieldError("reset_seed", "an integer 0..2^64-1");
    seed = it->get<uint64_t>();
  } else {
    absl::StatusOr<std::vector<double>> init = GetNumbers(record, "initial_state");
    if (!init.ok()) return FieldError("reset_seed or initial_state", "one of them");
    initial_state = *std::move(init);
  }
  absl::StatusOr<v1::ResetSessionResponse> reset = env.NewSession(*env_id, seed, initial_state);
  if (!reset.ok()) return reset.status();

  Checker check;
  check.Doubles(record, "initial_state", reset->state(), "reset");
  check.Floats(record, "reset_obs", reset->observation(), "reset");

  JsonWriter w;
  w.BeginObject();
  CopyIdentity(record, w, "episode");
  w.Key("initial_state").Doubles(AsSpan(reset->state()));
  w.Key("reset_obs").Floats(AsSpan(reset->observation()));
  w.Key("steps").BeginArray();
  double total = 0.0;
  v1::StepResponse last;
  google::protobuf::RepeatedField<double> state_before = reset->state();
  for (size_t k = 0; k < actions.size(); ++k) {
    absl::StatusOr<v1::StepResponse> r = env.Step(reset->session_id(), actions[k]);
    if (!r.ok()) {
      (void)env.Close(reset->session_id());
      return absl::Status(r.status().code(),
                          absl::StrCat("steps[", k, "]: ", r.status().message()));
    }
    const std::string where = absl::StrCat("step ", k);
    check.Doubles(steps[k], "s", state_before, where);
    check.Doubles(steps[k], "s_next", r->state(), where);
    check.Floats(steps[k], "obs", r->observation(), where);
    check.Number(steps[k], "r", r->reward(), where);
    check.Flag(steps[k], "term", r->terminated(), where);
    check.Flag(steps[k], "trunc", r->truncated(), where);
    w.BeginObject();
    w.Key("a");
    WriteAction(w, actions[k]);
    WriteStep(w, *r, /*with_trunc=*/true);
    w.EndObject();
    total += r->reward();
    state_before = r->state();
    last = *std::move(r);
  }
  w.EndArray();
  (void)env.Close(reset->session_id());

  const int length = static_cast<int>(actions.size());
  check.Number(record, "length", length, "");
  check.Number(record, "return", total, "");
  if (length > 0) {
    check.Flag(record, "terminated", last.terminated(), "");
    check.Flag(record, "truncated", last.truncated(), "");
  }
  w.Key("length").Int(length);
  w.Key("return").Double(total);
  w.Key("terminated").Bool(last.terminated());
  w.Key("truncated").Bool(last.truncated());
  w.Key("first_divergence");
  if (check.first_divergence().empty()) {
    w.Null();
  } else {
    w.String(check.first_divergence());
  }
  w.EndObject();
  return ReplayOutcome{w.str(), true, length, check.checked(), check.first_divergence()};
}

}  // namespace

absl::StatusOr<ReplayOutcome> ReplayRecord(EnvApi& env, const json& record) {
  if (!record.is_object()) return absl::InvalidArgumentError("record must be a JSON object");
  std::string kind;
  if (auto it = record.find("kind"); it != record.end() && it->is_string()) {
    kind = it->get<std::string>();
  } else {
    kind = record.contains("steps") ? "episode" : "transition";
  }
  if (kind == "transition") return ReplayTransition(env, record);
  if (kind == "episode") return ReplayEpisode(env, record);
  return FieldError("kind", "\"transition\" or \"episode\"");
}

}  // namespace xrl::client
