#include "core/report/report_builder.h"

#include <stdlib.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <optional>
#include <set>
#include <thread>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "core/envs/registry.h"
#include "core/explain/tree_export.h"
#include "core/report/charts.h"
#include "core/report/html.h"
#include "core/util/base64.h"
#include "core/util/file_io.h"
#include "core/util/shortest_double.h"
#include "core/util/subprocess.h"

namespace xrl::report {
namespace {

constexpr char kTeacherColor[] = "#4c72b0";
constexpr char kTreeColor[] = "#55a868";
constexpr char kLogRegColor[] = "#dd8452";

// A picture in the report: figures/<base>.svg and .png, plus the source it was rendered from.
struct Figure {
  std::string id;       // DOM id of its <img>
  std::string base;     // "figures/cartpole-v1-returns"
  std::string source;   // "figures/cartpole-v1-returns.gp" or ".dot"
  std::string caption;  // HTML
  std::string svg;      // filled in after rendering
};

std::string Fixed(double v, int decimals) { return absl::StrFormat("%.*f", decimals, v); }

std::string Percent(const std::optional<double>& v) {
  return v.has_value() ? absl::StrCat(Fixed(100.0 * *v, 1), "%") : "&ndash;";
}

std::string FitTime(const AgentResult& a) {
  return a.name == "teacher" ? absl::StrCat(Fixed(a.fit_seconds, 2), " s")
                             : absl::StrCat(Fixed(1000.0 * a.fit_seconds, 2), " ms");
}

std::string Color(const AgentResult& a) {
  if (a.name == "teacher") return kTeacherColor;
  if (a.name == "logreg") return kLogRegColor;
  return kTreeColor;
}

// The paper's figure numbers for this environment: returns, importances, tree.
int PaperFigureBase(const std::string& env_id) {
  if (env_id == "CartPole-v1") return 1;
  if (env_id == "MountainCar-v0") return 4;
  if (env_id == "Acrobot-v1") return 7;
  return 0;
}

std::string PaperRef(const std::string& env_id, int offset) {
  const int base = PaperFigureBase(env_id);
  return base == 0 ? "" : absl::StrCat(" (the paper's Figure ", base + offset, ")");
}

// A fresh scratch directory under `parent`.
absl::StatusOr<std::string> MakeScratchDir(const std::string& parent) {
  std::string pattern = parent + "/xrl-report-XXXXXX";
  if (mkdtemp(pattern.data()) == nullptr) {
    return absl::InternalError(absl::StrCat("cannot create a scratch directory in ", parent));
  }
  return pattern;
}

// Removes the scratch directory when the build ends, however it ends.
class ScratchDir {
 public:
  explicit ScratchDir(std::string path) : path_(std::move(path)) {}
  ~ScratchDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

std::string ImgTag(const Figure& f, const std::string& alt) {
  return absl::StrCat("<img class=\"figure\" id=\"", f.id, "\" alt=\"", HtmlEscape(alt),
                      "\" src=\"data:image/svg+xml;base64,", util::Base64Encode(f.svg), "\">");
}

std::string FigureHtml(const Figure& f, const std::string& alt, const std::string& command) {
  return absl::StrCat("<figure>", ImgTag(f, alt), "<figcaption>", f.caption, " Files: <a href=\"",
                      f.base, ".svg\">SVG</a>, <a href=\"", f.base,
                      ".png\">PNG</a>, source <a href=\"", f.source, "\">", HtmlEscape(f.source),
                      "</a>; made by <code>", HtmlEscape(command),
                      "</code>.</figcaption></figure>\n");
}

std::string ResultsTable(const EnvResults& e) {
  std::vector<std::vector<std::string>> rows;
  for (const AgentResult& a : e.agents) {
    rows.push_back({HtmlEscape(a.label), Fixed(a.mean_return, 1), Fixed(a.std_return, 1),
                    Fixed(a.min_return, 0), Fixed(a.max_return, 0), Percent(a.fidelity),
                    Percent(a.train_accuracy),
                    a.n_leaves > 0 ? std::to_string(a.n_leaves) : "&ndash;",
                    a.n_leaves > 0 ? std::to_string(a.depth) : "&ndash;", FitTime(a)});
  }
  return HtmlTable({"agent", "mean return", "std", "min", "max", "fidelity (on-policy)",
                    "train accuracy", "leaves", "depth", "fit time"},
                   rows, {false, true, true, true, true, true, true, true, true, true});
}

// The reference the project measures itself against: the same pipeline built from
// Stable-Baselines3 and scikit-learn on a 2-core machine of this kind (issue 6 of the project).
struct Reference {
  const char* env_id;
  double seconds;
  double returns[6];  // teacher, tree d1..d4, logreg
};
constexpr Reference kReferences[] = {
    {"CartPole-v1", 47, {500.0, 202.0, 202.0, 499.5, 498.0, 500.0}},
    {"MountainCar-v0", 199, {-109.0, -120.3, -120.3, -107.6, -109.6, -172.5}},
    {"Acrobot-v1", 228, {-72.1, -85.2, -83.5, -83.5, -89.3, -74.9}},
};

// Ours against the reference, for the paper's agents.
std::string ReferenceTable(const ReportInput& input) {
  static constexpr const char* kAgents[] = {"teacher", "tree-d1", "tree-d2",
                                            "tree-d3", "tree-d4", "logreg"};
  std::vector<std::vector<std::string>> rows;
  double reference_seconds = 0.0;
  for (const EnvResults& e : input.envs) {
    for (const Reference& ref : kReferences) {
      if (e.env_id != ref.env_id) continue;
      reference_seconds += ref.seconds;
      std::vector<std::string> row = {HtmlEscape(e.env_id)};
      for (int i = 0; i < 6; ++i) {
        const AgentResult* a = e.Find(kAgents[i]);
        row.push_back(absl::StrCat(a == nullptr ? "&ndash;" : Fixed(a->mean_return, 1), " / ",
                                   Fixed(ref.returns[i], 1)));
      }
      rows.push_back(std::move(row));
    }
  }
  if (rows.empty()) return "";
  return absl::StrCat(
      "<h2>Against the reference pipeline</h2>\n<p>Mean return, ours / the same pipeline built "
      "from Stable-Baselines3 and scikit-learn on a 2-core machine (figures from the project's "
      "issue 6). That pipeline took ",
      Fixed(reference_seconds, 0), " s for these environments; this one took ",
      Fixed(input.wall_seconds, 1), " s.</p>\n",
      HtmlTable({"environment", "PPO teacher", "tree d1", "tree d2", "tree d3", "tree d4",
                 "logistic regression"},
                rows, {false, true, true, true, true, true, true}));
}

// The quality targets: depth-3 trees near their teacher, small trees that solve the task.
std::string TargetsTable(const ReportInput& input) {
  std::vector<std::vector<std::string>> rows;
  auto best_of_depth = [](const EnvResults& e, int depth) -> const AgentResult* {
    const AgentResult* best = nullptr;
    for (const AgentResult& a : e.agents) {
      if (a.n_leaves > 0 && a.max_depth == depth &&
          (best == nullptr || a.mean_return > best->mean_return)) {
        best = &a;
      }
    }
    return best;
  };
  for (const EnvResults& e : input.envs) {
    const AgentResult* teacher = e.Find("teacher");
    const AgentResult* d3 = best_of_depth(e, 3);
    const AgentResult* d2 = best_of_depth(e, 2);
    const double threshold = (*envs::FindEnv(e.env_id))->reward_threshold;
    auto gap = [&](const AgentResult* a) {
      if (a == nullptr || teacher == nullptr) return std::string("&ndash;");
      const double g = (teacher->mean_return - a->mean_return) / std::abs(teacher->mean_return);
      return absl::StrCat(HtmlEscape(a->label), ": ", Fixed(a->mean_return, 1), " (",
                          Fixed(100.0 * g, 1), "% below the teacher; ",
                          g <= 0.05 ? "within 5%" : "not within 5%", g <= 0.02 ? ", within 2%" : "",
                          ")");
    };
    rows.push_back({HtmlEscape(e.env_id), gap(d3),
                    d2 == nullptr
                        ? "&ndash;"
                        : absl::StrCat(HtmlEscape(d2->label), ": ", Fixed(d2->mean_return, 1),
                                       d2->mean_return >= threshold ? " (solves it)"
                                                                    : " (does not solve it)")});
  }
  return absl::StrCat(
      "<h2>Targets</h2>\n<p>The best depth-3 tree against its teacher (the paper's sweet spot), "
      "and the best depth-2 tree against the solved threshold.</p>\n",
      HtmlTable({"environment", "best depth-3 tree", "best depth-2 tree"}, rows));
}

std::string SummaryTable(const ReportInput& input) {
  std::vector<std::string> header = {"environment"};
  std::vector<std::vector<std::string>> rows;
  std::vector<bool> numeric = {false};
  for (const EnvResults& e : input.envs) {
    // The paper's agents; other methods are in each environment's own table.
    std::vector<const AgentResult*> paper;
    for (const AgentResult& a : e.agents) {
      if (a.method.empty() || a.method == "bc") paper.push_back(&a);
    }
    if (header.size() == 1) {
      for (const AgentResult* a : paper) {
        header.push_back(a->label);
        numeric.push_back(true);
      }
    }
    std::vector<std::string> row = {
        absl::StrCat("<a href=\"#", EnvSlug(e.env_id), "\">", HtmlEscape(e.env_id), "</a>")};
    for (const AgentResult* ap : paper) {
      const AgentResult& a = *ap;
      row.push_back(absl::StrCat(Fixed(a.mean_return, 1), " &plusmn; ", Fixed(a.std_return, 1)));
    }
    rows.push_back(std::move(row));
  }
  return HtmlTable(header, rows, numeric);
}

// Tree agents of `method`, by max depth.
std::vector<const AgentResult*> TreesOf(const EnvResults& e, const std::string& method) {
  std::vector<const AgentResult*> trees;
  for (const AgentResult& a : e.agents) {
    if (a.method == method && a.n_leaves > 0) trees.push_back(&a);
  }
  std::stable_sort(trees.begin(), trees.end(), [](const AgentResult* x, const AgentResult* y) {
    return x->max_depth < y->max_depth;
  });
  return trees;
}

std::vector<std::string> TreeMethods(const EnvResults& e) {
  std::vector<std::string> methods;
  for (const char* m : {"bc", "dagger", "viper"}) {
    if (!TreesOf(e, m).empty()) methods.push_back(m);
  }
  return methods;
}

std::string MethodName(const std::string& method) {
  if (method == "bc") return "behaviour cloning";
  if (method == "dagger") return "DAgger";
  if (method == "viper") return "VIPER";
  return method;
}

// The name of the tree with the fewest leaves (then the smaller depth) whose mean return reaches
// the threshold; empty if none does.
std::string SmallestSolving(const EnvResults& e, double threshold) {
  const AgentResult* best = nullptr;
  for (const AgentResult& a : e.agents) {
    if (a.n_leaves == 0 || a.mean_return < threshold) continue;
    if (best == nullptr || a.n_leaves < best->n_leaves ||
        (a.n_leaves == best->n_leaves && a.max_depth < best->max_depth)) {
      best = &a;
    }
  }
  return best == nullptr ? "" : best->name;
}

// Return against depth per method, drawn when there is more to see than the paper's bars: more
// than one method or depths beyond 4.
std::optional<LineChart> FrontierChart(const EnvResults& e, double threshold) {
  const std::vector<std::string> methods = TreeMethods(e);
  int max_depth = 0;
  for (const std::string& m : methods) {
    for (const AgentResult* a : TreesOf(e, m)) max_depth = std::max(max_depth, a->max_depth);
  }
  if (methods.size() < 2 && max_depth <= 4) return std::nullopt;
  LineChart chart;
  chart.title = absl::StrCat(e.env_id, ": return against tree depth");
  chart.x_label = "max depth";
  chart.y_label = "mean return (100 episodes)";
  for (const std::string& m : methods) {
    chart.series.push_back(MethodName(m));
    chart.x.emplace_back();
    chart.y.emplace_back();
    for (const AgentResult* a : TreesOf(e, m)) {
      chart.x.back().push_back(a->max_depth);
      chart.y.back().push_back(a->mean_return);
    }
  }
  if (const AgentResult* teacher = e.Find("teacher")) {
    chart.references.push_back(teacher->mean_return);
    chart.reference_labels.push_back(absl::StrCat("teacher: ", Fixed(teacher->mean_return, 1)));
  }
  chart.references.push_back(threshold);
  chart.reference_labels.push_back(absl::StrCat("solved: ", util::ShortestDouble(threshold)));
  return chart;
}

// Per method, the smallest depth whose tree reaches the solved threshold.
std::string FrontierTable(const EnvResults& e, double threshold) {
  std::vector<std::vector<std::string>> rows;
  for (const std::string& m : TreeMethods(e)) {
    const AgentResult* found = nullptr;
    for (const AgentResult* a : TreesOf(e, m)) {
      if (a->mean_return >= threshold) {
        found = a;
        break;
      }
    }
    rows.push_back({HtmlEscape(MethodName(m)), found ? std::to_string(found->max_depth) : "none",
                    found ? std::to_string(found->n_leaves) : "&ndash;",
                    found ? Fixed(found->mean_return, 1) : "&ndash;"});
  }
  std::string html = HtmlTable({"method", "smallest solving depth", "leaves", "mean return"}, rows,
                               {false, true, true, true});
  const std::string smallest = SmallestSolving(e, threshold);
  const AgentResult* s = smallest.empty() ? nullptr : e.Find(smallest);
  absl::StrAppend(&html, "<p class=\"smallest\">Smallest tree that solves ", HtmlEscape(e.env_id),
                  " (mean return &ge; ", util::ShortestDouble(threshold), "): ",
                  s == nullptr ? "none of these"
                               : absl::StrCat("<b>", HtmlEscape(s->label), "</b>, ", s->n_leaves,
                                              " leaves, ", Fixed(s->mean_return, 1)),
                  ".</p>\n");
  return html;
}

constexpr char kStyle[] = R"css(
body { font-family: "DejaVu Sans", Arial, sans-serif; margin: 2em auto; max-width: 1100px;
       color: #222; line-height: 1.4; padding: 0 1em; }
h1 { font-size: 1.6em; } h2 { border-bottom: 1px solid #ccc; padding-bottom: .2em; margin-top: 2em; }
table { border-collapse: collapse; margin: 1em 0; font-size: .92em; }
th, td { border: 1px solid #ccc; padding: .25em .6em; } th { background: #f3f3f3; }
td.num, th.num { text-align: right; font-variant-numeric: tabular-nums; }
figure { margin: 1.5em 0; } figure img { max-width: 100%; border: 1px solid #eee; }
figcaption { font-size: .88em; color: #555; max-width: 900px; }
pre { background: #f7f7f7; padding: .6em; overflow-x: auto; font-size: .85em; }
code { background: #f3f3f3; padding: 0 .2em; } .meta { color: #555; }
)css";

// Marks every figure with the size it rendered at, so a headless browser can check them.
constexpr char kFigureCheck[] = R"js(
window.addEventListener('load', function () {
  var figures = document.querySelectorAll('img.figure');
  var rendered = 0;
  figures.forEach(function (img) {
    var ok = img.complete && img.naturalWidth > 0 && img.naturalHeight > 0;
    img.setAttribute('data-rendered', ok ? img.naturalWidth + 'x' + img.naturalHeight : 'failed');
    if (ok) rendered++;
  });
  document.body.setAttribute('data-figures', String(figures.length));
  document.body.setAttribute('data-figures-rendered', String(rendered));
});
)js";

}  // namespace

std::string EnvSlug(const std::string& env_id) {
  std::string slug;
  for (char c : env_id) {
    slug += std::isalnum(static_cast<unsigned char>(c)) ? static_cast<char>(std::tolower(c)) : '-';
  }
  return slug;
}

absl::StatusOr<std::vector<ReportFile>> BuildReport(const ReportInput& input,
                                                    const ReportOptions& options) {
  absl::StatusOr<std::string> scratch_path = MakeScratchDir(options.tmp_dir);
  if (!scratch_path.ok()) return scratch_path.status();
  const ScratchDir scratch(*scratch_path);
  std::error_code ec;
  std::filesystem::create_directories(scratch.path() + "/figures", ec);
  if (ec) return absl::InternalError(absl::StrCat("cannot create ", scratch.path(), "/figures"));

  std::vector<ReportFile> files;
  const std::string command =
      input.command.empty() ? "xrlctl pipeline" : input.command;  // shown with every figure
  std::string all_charts;                              // one gnuplot run draws every chart
  std::vector<std::string> dot_files;                  // one dot run draws every tree
  std::map<std::string, std::vector<Figure>> figures;  // env id -> its figures, in page order
  std::map<std::string, std::string> rules_html;       // env id -> its rules section
  std::map<std::string, std::string> weights_html;     // env id -> logistic-regression table
  std::map<std::string, std::string> frontier_html;    // env id -> smallest solving trees

  auto add_chart = [&](const std::string& env_id, Figure figure, const std::string& script) {
    files.push_back({figure.source, script});
    absl::StrAppend(&all_charts, script);
    figures[env_id].push_back(std::move(figure));
  };

  for (const EnvResults& e : input.envs) {
    absl::StatusOr<const envs::EnvSpec*> spec = envs::FindEnv(e.env_id);
    if (!spec.ok()) return absl::InvalidArgumentError(std::string(spec.status().message()));
    const std::string slug = EnvSlug(e.env_id);
    const auto path_of = [&](const std::string& name) {
      return absl::StrCat("figures/", slug, "-", name);
    };

    // Mean return of every agent against the solved threshold.
    BarChart returns;
    returns.title = absl::StrCat(e.env_id, ": mean return over ",
                                 e.agents.empty() ? 0 : e.agents[0].episodes, " episodes");
    returns.y_label = "return (mean, error bar = std)";
    for (const AgentResult& a : e.agents) {
      if (a.method != "" && a.method != "bc") continue;  // the paper's agents; others: frontier
      returns.categories.push_back(a.label);
      returns.values.push_back(a.mean_return);
      returns.errors.push_back(a.std_return);
      returns.colors.push_back(Color(a));
    }
    returns.reference = (*spec)->reward_threshold;
    returns.reference_label =
        absl::StrCat("solved: ", util::ShortestDouble(returns.reference.value()));
    {
      const std::string base = path_of("returns");
      add_chart(e.env_id,
                {absl::StrCat("fig-", slug, "-returns"), base, base + ".gp",
                 absl::StrCat("Mean return of the teacher and each student over 100 episodes, "
                              "error bars one standard deviation, dashed line the solved "
                              "threshold",
                              PaperRef(e.env_id, 0), "."),
                 ""},
                GnuplotScript(returns, base + ".svg", base + ".png"));
    }

    // Trees: rules files and pictures; the depth-3 tree's importances. The behaviour-cloning
    // depth-3 tree is the paper's figure; with other methods, the smallest tree that solves the
    // task is drawn as well.
    const std::string smallest = SmallestSolving(e, (*spec)->reward_threshold);
    std::string rules;
    for (const AgentResult& agent : e.agents) {
      auto found = e.tree_rules.find(agent.name);
      if (found == e.tree_rules.end()) continue;
      const std::string& name = agent.name;
      const nlohmann::json& rules_json = found->second;
      absl::StatusOr<students::DecisionTree> tree = explain::TreeFromRulesJson(rules_json);
      if (!tree.ok()) {
        return absl::InvalidArgumentError(
            absl::StrCat(e.env_id, " ", name, ": ", tree.status().message()));
      }
      const std::string text = explain::TreeRulesText(*tree, 4, /*action_names=*/true);
      files.push_back({absl::StrCat("rules/", slug, "-", name, ".json"), rules_json.dump(2)});
      files.push_back({absl::StrCat("rules/", slug, "-", name, ".txt"), text});
      absl::StrAppend(&rules, "<details><summary>", HtmlEscape(agent.label), " (",
                      tree->num_leaves(), " leaves): <a href=\"rules/", slug, "-", name,
                      ".txt\">text</a>, <a href=\"rules/", slug, "-", name,
                      ".json\">JSON</a></summary><pre>", HtmlEscape(text),
                      "</pre><details><summary>rules JSON</summary><pre>",
                      HtmlEscape(rules_json.dump(2)), "</pre></details></details>\n");
      const std::string base = path_of(name);
      files.push_back({base + ".dot", explain::TreeDot(*tree)});
      dot_files.push_back(base + ".dot");
      if (name == "tree-d3") {
        const std::vector<double> importances = tree->FeatureImportances();
        BarChart chart;
        chart.title = absl::StrCat(e.env_id, ": feature importances of the depth-3 tree");
        chart.y_label = "importance (impurity decrease, sums to 1)";
        chart.categories = (*spec)->observation_names;
        chart.values = importances;
        chart.colors.assign(importances.size(), kTreeColor);
        const std::string ibase = path_of("importances-d3");
        add_chart(e.env_id,
                  {absl::StrCat("fig-", slug, "-importances"), ibase, ibase + ".gp",
                   absl::StrCat("Feature importances of the depth-3 tree (normalised total "
                                "impurity decrease per feature)",
                                PaperRef(e.env_id, 1), "."),
                   ""},
                  GnuplotScript(chart, ibase + ".svg", ibase + ".png"));
        figures[e.env_id].push_back(
            {absl::StrCat("fig-", slug, "-tree-d3"), base, base + ".dot",
             absl::StrCat("The depth-3 tree: each box a test on one feature (True to the left) or "
                          "a leaf with its action, coloured by majority action",
                          PaperRef(e.env_id, 2), "."),
             ""});
      }
      if (name == smallest && name != "tree-d3") {
        figures[e.env_id].push_back(
            {absl::StrCat("fig-", slug, "-smallest"), base, base + ".dot",
             absl::StrCat("The smallest tree that solves ", e.env_id, ": ", agent.label, ", ",
                          tree->num_leaves(), " leaves, mean return ", Fixed(agent.mean_return, 1),
                          "."),
             ""});
      }
    }
    if (std::optional<LineChart> frontier = FrontierChart(e, (*spec)->reward_threshold)) {
      const std::string base = path_of("frontier");
      add_chart(e.env_id,
                {absl::StrCat("fig-", slug, "-frontier"), base, base + ".gp",
                 "Mean return over 100 episodes against the trees' max depth, per method; dashed: "
                 "the teacher and the solved threshold.",
                 ""},
                GnuplotScript(*frontier, base + ".svg", base + ".png"));
      frontier_html[e.env_id] = FrontierTable(e, (*spec)->reward_threshold);
    }
    rules_html[e.env_id] = rules;

    // The logistic regression's weights, one series per logit row.
    if (e.logreg.is_object() && e.logreg.contains("coef")) {
      const std::vector<std::vector<double>> coef = e.logreg["coef"];
      const std::vector<int> classes = e.logreg.value("classes", std::vector<int>{});
      const bool standardized = e.logreg.contains("mean") && !e.logreg["mean"].empty();
      GroupedBarChart chart;
      chart.title = absl::StrCat(e.env_id, ": logistic-regression weights",
                                 standardized ? " (standardised features)" : "");
      chart.y_label = "weight";
      chart.categories = (*spec)->observation_names;
      auto action_name = [&](int a) {
        return a >= 0 && a < (*spec)->num_actions() ? (*spec)->action_names[a] : std::to_string(a);
      };
      for (size_t r = 0; r < coef.size(); ++r) {
        if (coef.size() == 1 && classes.size() == 2) {
          chart.series.push_back(absl::StrCat("log-odds of ", action_name(classes[1]), " vs ",
                                              action_name(classes[0])));
        } else {
          chart.series.push_back(r < classes.size() ? action_name(classes[r]) : std::to_string(r));
        }
      }
      chart.values = coef;
      const std::string base = path_of("logreg-weights");
      add_chart(e.env_id,
                {absl::StrCat("fig-", slug, "-logreg-weights"), base, base + ".gp",
                 absl::StrCat("Weights of the logistic regression, per action's logit",
                              standardized ? ", on standardised features" : "", "."),
                 ""},
                GnuplotScript(chart, base + ".svg", base + ".png"));
      std::vector<std::vector<std::string>> rows;
      for (size_t r = 0; r < coef.size(); ++r) {
        std::vector<std::string> row = {HtmlEscape(chart.series[r])};
        for (double w : coef[r]) row.push_back(Fixed(w, 4));
        rows.push_back(std::move(row));
      }
      std::vector<std::string> header = {"logit"};
      for (const std::string& n : chart.categories) header.push_back(n);
      weights_html[e.env_id] = HtmlTable(header, rows, std::vector<bool>(header.size(), true));
    }
  }

  // Render: one gnuplot process for all charts, one dot process for all trees.
  for (const ReportFile& f : files) {
    const std::string path = absl::StrCat(scratch.path(), "/", f.path);
    std::filesystem::create_directories(std::filesystem::path(path).parent_path(), ec);
    if (absl::Status s = util::WriteFileAtomically(path, f.content); !s.ok()) return s;
  }
  if (absl::Status s = util::WriteFileAtomically(scratch.path() + "/charts.gp", all_charts);
      !s.ok()) {
    return s;
  }
  // gnuplot and dot run side by side. PNG is rendered only for the trees shown as figures (dot's
  // cairo PNG output costs ~90 ms a tree; SVG ~4 ms).
  absl::Status plotted;
  std::thread plotter([&] {
    plotted = util::RunProgram({options.gnuplot, "charts.gp"}, scratch.path(),
                               scratch.path() + "/gnuplot.log");
  });
  absl::Status drawn;
  if (!dot_files.empty()) {
    std::vector<std::string> argv = {options.dot, "-Tsvg", "-O"};
    argv.insert(argv.end(), dot_files.begin(), dot_files.end());
    drawn = util::RunProgram(argv, scratch.path(), scratch.path() + "/dot.log");
    std::vector<std::string> png = {options.dot, "-Tpng", "-O"};
    for (const auto& [env_id, list] : figures) {
      for (const Figure& f : list) {
        if (f.source.ends_with(".dot")) png.push_back(f.source);
      }
    }
    if (drawn.ok() && png.size() > 3) {
      drawn = util::RunProgram(png, scratch.path(), scratch.path() + "/dot.log");
    }
  }
  plotter.join();
  if (!plotted.ok()) {
    return absl::Status(plotted.code(), absl::StrCat("plotting with gnuplot (Debian package "
                                                     "gnuplot-nox): ",
                                                     plotted.message()));
  }
  if (!drawn.ok()) {
    return absl::Status(drawn.code(), absl::StrCat("drawing trees with Graphviz dot (Debian "
                                                   "package graphviz): ",
                                                   drawn.message()));
  }
  // Collect the rendered pictures (dot -O names them <input>.svg: file.dot.svg).
  std::set<std::string> shown;  // bases of the pictures that are figures
  for (auto& [env_id, list] : figures) {
    for (Figure& f : list) {
      const bool from_dot = f.source.ends_with(".dot");
      for (const char* ext : {".svg", ".png"}) {
        const std::string rendered =
            absl::StrCat(scratch.path(), "/", from_dot ? f.source : f.base, ext);
        absl::StatusOr<std::string> bytes = util::ReadFile(rendered);
        if (!bytes.ok()) {
          return absl::InternalError(absl::StrCat("renderer wrote no ", f.base, ext));
        }
        if (std::string(ext) == ".svg") f.svg = *bytes;
        files.push_back({f.base + ext, *std::move(bytes)});
      }
      shown.insert(f.base);
    }
  }
  for (const std::string& dot : dot_files) {
    // Pictures of the trees not shown inline (depths other than 3) are files only.
    const std::string base = dot.substr(0, dot.size() - 4);
    if (shown.contains(base)) continue;
    absl::StatusOr<std::string> bytes =
        util::ReadFile(absl::StrCat(scratch.path(), "/", dot, ".svg"));
    if (!bytes.ok()) return absl::InternalError(absl::StrCat("dot wrote no ", dot, ".svg"));
    files.push_back({base + ".svg", *std::move(bytes)});
  }

  const nlohmann::json results = ToJson(input);
  files.push_back({"results.json", results.dump(2)});
  files.push_back({"results.csv", ResultsCsv(input)});

  std::string html = absl::StrCat(
      "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>",
      HtmlEscape(input.title), "</title>\n<style>", kStyle, "</style>\n</head>\n<body>\n<h1>",
      HtmlEscape(input.title), "</h1>\n<p class=\"meta\">Made by <code>", HtmlEscape(command),
      "</code> (seed ", input.seed, ", pipeline wall time ", Fixed(input.wall_seconds, 1),
      " s). The same figures as files: <a href=\"results.json\">results.json</a>, <a "
      "href=\"results.csv\">results.csv</a>, <code>figures/</code> (SVG, PNG and the gnuplot / DOT "
      "sources) and <code>rules/</code> (every tree as JSON and text).</p>\n",
      "<h2>Summary: mean return &plusmn; std over 100 episodes</h2>\n", SummaryTable(input),
      TargetsTable(input), ReferenceTable(input));
  for (const EnvResults& e : input.envs) {
    const envs::EnvSpec* spec = *envs::FindEnv(e.env_id);
    absl::StrAppend(
        &html, "<section id=\"", EnvSlug(e.env_id), "\">\n<h2>", HtmlEscape(e.env_id),
        "</h2>\n<p>Teacher: PPO trained for ", e.teacher_timesteps,
        " environment steps. Students: fitted on ", e.dataset_rows,
        " (observation, teacher action) pairs. Every agent evaluated over ",
        e.agents.empty() ? 0 : e.agents[0].episodes,
        " episodes; fidelity is the fraction of the states a student visits on which it "
        "takes the teacher's action. Solved threshold: ",
        util::ShortestDouble(spec->reward_threshold), ".</p>\n", ResultsTable(e));
    for (const Figure& f : figures[e.env_id]) {
      absl::StrAppend(&html, FigureHtml(f, f.id, command));
      if (f.id.ends_with("-logreg-weights")) absl::StrAppend(&html, weights_html[e.env_id]);
      if (f.id.ends_with("-frontier")) absl::StrAppend(&html, frontier_html[e.env_id]);
    }
    absl::StrAppend(&html, "<h3>Rules of every tree</h3>\n", rules_html[e.env_id], "</section>\n");
  }
  absl::StrAppend(&html, "<script>", kFigureCheck, "</script>\n</body>\n</html>\n");
  files.insert(files.begin(), {"index.html", std::move(html)});
  return files;
}

}  // namespace xrl::report
