#include "core/data/dataset_io.h"

#include <charconv>
#include <cmath>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "core/envs/registry.h"
#include "core/util/file_io.h"
#include "core/util/json_reader.h"
#include "core/util/quote.h"
#include "core/util/shortest_double.h"

namespace xrl::data {
namespace {

// The largest finite float32, as a double.
constexpr double kFloat32Max = 3.4028234663852886e38;
// The largest episode id (int32's maximum, as episode ids are stored).
constexpr int kMaxEpisode = std::numeric_limits<int>::max();

absl::Status CsvError(int line, int column, const std::string& what) {
  return absl::InvalidArgumentError(
      absl::StrCat("CSV line ", line, ", column ", column, ": ", what));
}

// Where the columns are: the observation columns (the first obs_dim, in any order) and the
// optional extra columns after action.
struct Layout {
  // obs_column[j]: the header position of observation j.
  std::vector<int> obs_column;
  int episode = -1;
  int value = -1;
  int prob0 = -1;
  int columns = 0;
};

// The observation index a header cell names: "obs_j" or the environment's name of observation j
// (surrounding spaces and case ignored: "Cart Position", "cart position"); -1 for neither.
int ObservationIndex(absl::string_view cell, const std::vector<std::string>& names, int obs_dim) {
  cell = absl::StripAsciiWhitespace(cell);
  for (int j = 0; j < obs_dim; ++j) {
    if (cell == absl::StrCat("obs_", j)) return j;
    if (j < static_cast<int>(names.size()) && absl::EqualsIgnoreCase(cell, names[j])) return j;
  }
  return -1;
}

absl::StatusOr<Layout> ParseHeader(const std::vector<std::string>& header, int obs_dim,
                                   int num_actions, const envs::EnvSpec& spec) {
  Layout layout;
  layout.columns = static_cast<int>(header.size());
  layout.obs_column.assign(obs_dim, -1);
  const std::string allowed =
      absl::StrCat("the first ", obs_dim, " columns name the observations of ", spec.id,
                   ", in any order, as obs_0..obs_", obs_dim - 1, " or by name (",
                   absl::StrJoin(spec.observation_names, ", "), "), then comes 'action'");
  for (int c = 0; c < obs_dim; ++c) {
    if (c >= layout.columns) {
      return CsvError(1, c + 1, absl::StrCat("too few columns: ", allowed));
    }
    const int j = ObservationIndex(header[c], spec.observation_names, obs_dim);
    if (j < 0) {
      return CsvError(1, c + 1,
                      absl::StrCat(util::Quote(header[c]), " is not an observation: ", allowed));
    }
    if (layout.obs_column[j] >= 0) {
      return CsvError(1, c + 1,
                      absl::StrCat(util::Quote(header[c]), " names observation ", j,
                                   " again (column ", layout.obs_column[j] + 1, "): ", allowed));
    }
    layout.obs_column[j] = c;
  }
  if (obs_dim >= layout.columns || header[obs_dim] != "action") {
    return CsvError(1, obs_dim + 1, "expected column 'action' after the observations");
  }
  for (int j = obs_dim + 1; j < layout.columns; ++j) {
    if (header[j] == "episode") {
      layout.episode = j;
    } else if (header[j] == "value") {
      layout.value = j;
    } else if (header[j] == "prob_0") {
      layout.prob0 = j;
      for (int k = 0; k < num_actions; ++k) {
        if (j + k >= layout.columns || header[j + k] != absl::StrCat("prob_", k)) {
          return CsvError(1, j + k + 1, absl::StrCat("expected prob_0..prob_", num_actions - 1));
        }
      }
      j += num_actions - 1;
    } else {
      return CsvError(1, j + 1, absl::StrCat("unknown column '", header[j], "'"));
    }
  }
  return layout;
}

bool ParseNumber(absl::string_view cell, double* out) {
  while (!cell.empty() && (cell.front() == ' ' || cell.front() == '\t')) cell.remove_prefix(1);
  while (!cell.empty() && (cell.back() == ' ' || cell.back() == '\t' || cell.back() == '\r')) {
    cell.remove_suffix(1);
  }
  if (!cell.empty() && cell.front() == '+') cell.remove_prefix(1);
  if (cell.empty()) return false;
  const auto [ptr, ec] = std::from_chars(cell.data(), cell.data() + cell.size(), *out);
  return ec == std::errc() && ptr == cell.data() + cell.size();
}

// The action-kind part of one CSV row: checks and appends the action cell (discrete: and the
// probability cells) of `cells` to `d`.
absl::Status AppendActions(const Layout& layout, const std::vector<double>& cells,
                           const std::vector<absl::string_view>& row, const envs::EnvSpec& spec,
                           int line_no, Dataset& d) {
  const double a = cells[d.obs_dim];
  if (a != std::floor(a) || a < 0 || a >= d.num_actions) {
    return CsvError(line_no, d.obs_dim + 1,
                    absl::StrCat("action ", std::string(row[d.obs_dim]), " is not one of 0..",
                                 d.num_actions - 1, " (", spec.id, ")"));
  }
  d.actions.push_back(static_cast<int>(a));
  if (layout.prob0 < 0) return absl::OkStatus();
  for (int k = 0; k < d.num_actions; ++k) {
    const double p = cells[layout.prob0 + k];
    if (p < 0.0 || p > 1.0) {
      return CsvError(line_no, layout.prob0 + k + 1, "probability outside [0, 1]");
    }
    d.probs.push_back(p);
  }
  return absl::OkStatus();
}

absl::Status AppendActions(const Layout& /*layout*/, const std::vector<double>& cells,
                           const std::vector<absl::string_view>& row, const envs::EnvSpec& spec,
                           int line_no, ContinuousDataset& d) {
  // Refused rather than clipped: a value outside the space is not what the teacher did. The
  // float32 value is what is stored and what the environment would be given; a double beyond
  // float32's range has none.
  const double a = cells[d.obs_dim];
  const float f =
      std::abs(a) <= kFloat32Max ? static_cast<float>(a) : std::numeric_limits<float>::infinity();
  const envs::BoxSpace& box = spec.action_box;
  if (!std::isfinite(f) || !box.Contains(std::span<const float>(&f, 1))) {
    return CsvError(line_no, d.obs_dim + 1,
                    absl::StrCat("action ", util::Quote(row[d.obs_dim]), " is outside ", spec.id,
                                 "'s action space: allowed [", box.low[0], ", ", box.high[0], "]"));
  }
  d.actions.push_back(f);
  return absl::OkStatus();
}

}  // namespace

template <rl::ActionSpace Space>
absl::StatusOr<DatasetOf<Space>> ParseCsv(const std::string& text, const std::string& env_id) {
  absl::StatusOr<const envs::EnvSpec*> spec = envs::FindEnv(env_id);
  if (!spec.ok()) return spec.status();
  if ((*spec)->continuous_actions() != Space::kContinuous) {
    return absl::InvalidArgumentError(absl::StrCat(
        env_id, (*spec)->continuous_actions()
                    ? " has continuous actions: read its CSV with ParseCsv<rl::Box>"
                    : " has discrete actions: read its CSV with ParseCsv<rl::Discrete>"));
  }
  DatasetOf<Space> d;
  d.env_id = env_id;
  d.obs_dim = (*spec)->obs_dim();
  // The prob_ columns the header may have: one per discrete action; for Box, one pseudo-class so
  // that a stray prob_0 column parses as one column and is refused below.
  int prob_columns = 1;
  if constexpr (Space::kContinuous) {
    d.action_dim = (*spec)->action_dim();
    if (d.action_dim != 1) {
      return absl::UnimplementedError("CSV datasets hold one action value per row");
    }
  } else {
    d.num_actions = (*spec)->num_actions();
    prob_columns = d.num_actions;
  }

  absl::string_view body = text;
  // A byte order mark (spreadsheet programs write one) is not part of the first column's name.
  if (absl::StartsWith(body, "\xEF\xBB\xBF")) body.remove_prefix(3);
  std::vector<absl::string_view> lines = absl::StrSplit(body, '\n');
  while (!lines.empty() && (lines.back().empty() || lines.back() == "\r")) lines.pop_back();
  if (lines.empty()) return CsvError(1, 1, "empty file: a header and at least one row are needed");
  std::string header_line(lines[0]);
  if (!header_line.empty() && header_line.back() == '\r') header_line.pop_back();
  const std::vector<std::string> header = absl::StrSplit(header_line, ',');
  absl::StatusOr<Layout> layout = ParseHeader(header, d.obs_dim, prob_columns, **spec);
  if (!layout.ok()) return layout.status();
  if (Space::kContinuous && layout->prob0 >= 0) {
    return CsvError(1, layout->prob0 + 1, "continuous-action datasets have no prob_ columns");
  }

  std::vector<double> cells(layout->columns);
  for (size_t li = 1; li < lines.size(); ++li) {
    const int line_no = static_cast<int>(li) + 1;
    const std::vector<absl::string_view> row = absl::StrSplit(lines[li], ',');
    if (static_cast<int>(row.size()) != layout->columns) {
      return CsvError(line_no, std::min<int>(row.size(), layout->columns) + 1,
                      absl::StrCat("expected ", layout->columns, " columns, found ", row.size()));
    }
    for (int j = 0; j < layout->columns; ++j) {
      if (!ParseNumber(row[j], &cells[j])) {
        return CsvError(line_no, j + 1, absl::StrCat(util::Quote(row[j]), " is not a number"));
      }
      if (!std::isfinite(cells[j])) {
        return CsvError(line_no, j + 1, "NaN and infinity are not allowed");
      }
      // Observations are float32: a larger value has no float32 form (actions: AppendActions).
      if (j < d.obs_dim && std::abs(cells[j]) > kFloat32Max) {
        return CsvError(line_no, j + 1,
                        absl::StrCat(util::Quote(row[j]),
                                     " is outside the float32 range (|x| <= ", kFloat32Max, ")"));
      }
    }
    for (int j = 0; j < d.obs_dim; ++j) {
      d.obs.push_back(static_cast<float>(cells[layout->obs_column[j]]));
    }
    if (absl::Status s = AppendActions(*layout, cells, row, **spec, line_no, d); !s.ok()) {
      return s;
    }
    if (layout->episode >= 0) {
      const double e = cells[layout->episode];
      if (e != std::floor(e) || e < 0 || e > kMaxEpisode) {
        return CsvError(line_no, layout->episode + 1,
                        absl::StrCat("episode ", util::Quote(row[layout->episode]),
                                     " is out of range: allowed whole numbers 0..", kMaxEpisode));
      }
      d.episode_ids.push_back(static_cast<int>(e));
    }
    if (layout->value >= 0) d.values.push_back(cells[layout->value]);
  }
  if (d.size() == 0) return CsvError(2, 1, "no data rows");
  return d;
}

template <rl::ActionSpace Space>
absl::StatusOr<DatasetOf<Space>> ReadCsv(const std::string& path, const std::string& env_id) {
  absl::StatusOr<std::string> text = util::ReadFile(path);
  if (!text.ok()) return text.status();
  absl::StatusOr<DatasetOf<Space>> d = ParseCsv<Space>(*text, env_id);
  if (!d.ok()) {
    return absl::Status(d.status().code(), absl::StrCat(path, ": ", d.status().message()));
  }
  return d;
}

template <rl::ActionSpace Space>
std::string FormatCsv(const DatasetOf<Space>& d) {
  bool probs = false;
  if constexpr (!Space::kContinuous) probs = !d.probs.empty();
  std::vector<std::string> header;
  for (int j = 0; j < d.obs_dim; ++j) header.push_back(absl::StrCat("obs_", j));
  header.push_back("action");
  if (!d.episode_ids.empty()) header.push_back("episode");
  if (!d.values.empty()) header.push_back("value");
  for (int k = 0; probs && k < d.num_outputs(); ++k) header.push_back(absl::StrCat("prob_", k));
  std::string out = absl::StrJoin(header, ",") + "\n";
  for (int i = 0; i < d.size(); ++i) {
    for (int j = 0; j < d.obs_dim; ++j) {
      // The float's exact value as a double: parses back to the same float.
      absl::StrAppend(&out, util::ShortestDouble(static_cast<double>(d.row(i)[j])), ",");
    }
    if constexpr (Space::kContinuous) {
      absl::StrAppend(&out, util::ShortestDouble(static_cast<double>(d.action(i)[0])));
    } else {
      absl::StrAppend(&out, d.actions[i]);
    }
    if (!d.episode_ids.empty()) absl::StrAppend(&out, ",", d.episode_ids[i]);
    if (!d.values.empty()) absl::StrAppend(&out, ",", util::ShortestDouble(d.values[i]));
    if constexpr (!Space::kContinuous) {
      for (int k = 0; probs && k < d.num_actions; ++k) {
        absl::StrAppend(&out, ",", util::ShortestDouble(d.probs[i * d.num_actions + k]));
      }
    }
    out += "\n";
  }
  return out;
}

template <rl::ActionSpace Space>
absl::Status WriteCsv(const DatasetOf<Space>& d, const std::string& path) {
  return util::WriteFileAtomically(path, FormatCsv(d));
}

namespace {

// The JSON "format" and the key of num_outputs() of each kind.
template <rl::ActionSpace Space>
constexpr const char* kJsonFormat = Space::kContinuous ? "xrl.continuous_dataset" : "xrl.dataset";
template <rl::ActionSpace Space>
constexpr const char* kOutputsKey = Space::kContinuous ? "action_dim" : "num_actions";

}  // namespace

template <rl::ActionSpace Space>
nlohmann::json DatasetToJson(const DatasetOf<Space>& d) {
  nlohmann::json j = {
      {"format", kJsonFormat<Space>}, {"version", kDatasetFormatVersion},    {"env_id", d.env_id},
      {"obs_dim", d.obs_dim},         {kOutputsKey<Space>, d.num_outputs()}, {"obs", d.obs},
      {"actions", d.actions},         {"episode_ids", d.episode_ids},        {"values", d.values}};
  if constexpr (!Space::kContinuous) j["probs"] = d.probs;
  return j;
}

template <rl::ActionSpace Space>
absl::StatusOr<DatasetOf<Space>> DatasetFromJson(const nlohmann::json& j) {
  util::JsonReader r(j);
  r.ReadHeader(kJsonFormat<Space>, kDatasetFormatVersion,
               Space::kContinuous ? "continuous dataset" : "dataset");
  DatasetOf<Space> d;
  r.Read("env_id", &d.env_id);
  r.Read("obs_dim", &d.obs_dim);
  if constexpr (Space::kContinuous) {
    r.Read("action_dim", &d.action_dim);
  } else {
    r.Read("num_actions", &d.num_actions);
  }
  r.Read("obs", &d.obs);
  r.Read("actions", &d.actions);
  r.Read("episode_ids", &d.episode_ids);
  if constexpr (!Space::kContinuous) r.Read("probs", &d.probs);
  r.Read("values", &d.values);
  if (!r.ok()) return r.status();
  if (absl::Status s = d.Validate(); !s.ok()) return s;
  if (d.size() == 0) return absl::InvalidArgumentError("dataset has no rows");
  return d;
}

// Every function above, for both action kinds.
template absl::StatusOr<Dataset> ParseCsv<rl::Discrete>(const std::string&, const std::string&);
template absl::StatusOr<ContinuousDataset> ParseCsv<rl::Box>(const std::string&,
                                                             const std::string&);
template absl::StatusOr<Dataset> ReadCsv<rl::Discrete>(const std::string&, const std::string&);
template absl::StatusOr<ContinuousDataset> ReadCsv<rl::Box>(const std::string&, const std::string&);
template std::string FormatCsv(const Dataset&);
template std::string FormatCsv(const ContinuousDataset&);
template absl::Status WriteCsv(const Dataset&, const std::string&);
template absl::Status WriteCsv(const ContinuousDataset&, const std::string&);
template nlohmann::json DatasetToJson(const Dataset&);
template nlohmann::json DatasetToJson(const ContinuousDataset&);
template absl::StatusOr<Dataset> DatasetFromJson<rl::Discrete>(const nlohmann::json&);
template absl::StatusOr<ContinuousDataset> DatasetFromJson<rl::Box>(const nlohmann::json&);

}  // namespace xrl::data
