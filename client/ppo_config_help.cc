#include "client/ppo_config_help.h"

#include <nlohmann/json.hpp>
#include <sstream>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/string_view.h"
#include "client/table_printer.h"
#include "core/envs/registry.h"
#include "core/rl/gaussian_ppo_config.h"
#include "core/rl/ppo_config.h"
#include "xrl/v1/jobs.pb.h"

namespace xrl::client {
namespace {

// The allowed part of a Validate() message: after "allowed " or "is not one of: ".
std::string AllowedPart(const absl::Status& s) {
  const absl::string_view m = s.message();
  for (absl::string_view marker : {absl::string_view("allowed "), absl::string_view("one of: ")}) {
    const size_t at = m.find(marker);
    if (at != absl::string_view::npos) return std::string(m.substr(at + marker.size()));
  }
  return std::string(m);
}

// Validate() of the Pendulum-v1 preset (which has every key, the Gaussian ones too) with `key`
// set to `probe`; OkStatus also when the probe does not apply.
absl::Status Probe(const std::string& key, const nlohmann::json& probe) {
  absl::StatusOr<rl::GaussianPpoConfig> c = rl::GaussianPpoPreset("Pendulum-v1");
  if (!c.ok()) return absl::OkStatus();
  if (!rl::ApplyJson(nlohmann::json{{key, probe}}, &*c).ok()) return absl::OkStatus();
  return c->Validate();
}

}  // namespace

std::string PpoKeyRange(const std::string& key) {
  absl::StatusOr<rl::GaussianPpoConfig> preset = rl::GaussianPpoPreset("Pendulum-v1");
  if (!preset.ok()) return "";
  const nlohmann::json j = rl::ToJson(*preset);
  const auto value = j.find(key);
  if (value == j.end()) return "";
  if (value->is_boolean()) return "true or false";
  std::vector<nlohmann::json> probes;
  if (value->is_string()) probes = {"?"};
  if (value->is_array()) probes = {nlohmann::json::array(), nlohmann::json::array({0})};
  if (value->is_number_integer() && !value->is_number_unsigned()) probes = {-1000000000};
  if (value->is_number_unsigned()) probes = {-1000000000};
  if (value->is_number_float()) probes = {-1e9};
  std::string out;
  for (const nlohmann::json& probe : probes) {
    const absl::Status s = Probe(key, probe);
    if (s.ok()) continue;
    if (!out.empty()) out += ", ";
    // "hidden (layer width) = 0 is out of range: allowed 1..1024" -> "layer width 1..1024".
    const absl::string_view m = s.message();
    const size_t open = m.find('(');
    const size_t close = m.find(')');
    if (value->is_array() && open != absl::string_view::npos && close > open) {
      out += std::string(m.substr(open + 1, close - open - 1)) + " ";
    }
    out += AllowedPart(s);
  }
  return out.empty() ? "any" : out;
}

std::string PpoConfigKeysHelp() {
  struct Column {
    std::string env;
    nlohmann::json values;
  };
  std::vector<Column> columns;
  for (const envs::EnvSpec& env : envs::RegisteredEnvs()) {
    if (absl::StatusOr<rl::PpoConfig> c = rl::PpoPreset(env.id); c.ok()) {
      columns.push_back({env.id, rl::ToJson(*c)});
    }
  }
  for (const envs::EnvSpec& env : envs::ContinuousEnvs()) {
    if (absl::StatusOr<rl::GaussianPpoConfig> c = rl::GaussianPpoPreset(env.id); c.ok()) {
      columns.push_back({env.id, rl::ToJson(*c)});
    }
  }
  std::vector<std::string> headers = {"KEY", "RANGE"};
  for (const Column& c : columns) headers.push_back(c.env);
  TablePrinter table(headers);
  const google::protobuf::Descriptor& overrides = *v1::PpoOverrides::descriptor();
  for (int k = 0; k < overrides.field_count(); ++k) {
    const std::string& key = overrides.field(k)->name();
    std::vector<std::string> row = {key, PpoKeyRange(key)};
    for (const Column& c : columns) {
      const auto v = c.values.find(key);
      row.push_back(v == c.values.end() ? "-"
                                        : (v->is_string() ? v->get<std::string>() : v->dump()));
    }
    table.AddRow(std::move(row));
  }
  std::ostringstream out;
  table.Print(out);
  return out.str();
}

}  // namespace xrl::client
