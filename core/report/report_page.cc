#include "core/report/report_page.h"

#include <algorithm>
#include <cassert>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "core/report/agent_selection.h"
#include "core/report/format.h"
#include "core/report/html.h"
#include "core/report/paper_reference.h"
#include "core/util/base64.h"
#include "core/util/shortest_double.h"

namespace xrl::report {
namespace {

constexpr char kStyle[] = R"css(
body { font-family: "DejaVu Sans", Arial, sans-serif; margin: 2em auto; max-width: 1100px;
       color: #222; line-height: 1.4; padding: 0 1em; }
h1 { font-size: 1.6em; } h2 { border-bottom: 1px solid #ccc; padding-bottom: .2em; margin-top: 2em; }
table { border-collapse: collapse; margin: 1em 0; font-size: .92em; }
th, td { border: 1px solid #ccc; padding: .25em .6em; } th { background: #f3f3f3; }
td.num, th.num { text-align: right; font-variant-numeric: tabular-nums; }
figure { margin: 1.5em 0; } figure img { max-width: 100%; border: 1px solid #eee; }
figcaption { font-size: .88em; color: #555; max-width: 900px; }
figure.tree { overflow-x: auto; } figure.tree img { max-width: none; }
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

std::string Percent(const std::optional<double>& v) {
  return v.has_value() ? absl::StrCat(Fixed(100.0 * *v, 1), "%") : "&ndash;";
}

std::string FitTime(const AgentResult& a) {
  return a.name == "teacher" ? absl::StrCat(Fixed(a.fit_seconds, 2), " s")
                             : absl::StrCat(Fixed(1000.0 * a.fit_seconds, 2), " ms");
}

// `attributes`: extra attributes of the <figure> element (" style=\"...\""), or "".
std::string FigureHtml(const PlannedFigure& f, const std::string& svg, const std::string& command,
                       const std::string& attributes = "") {
  return absl::StrCat(
      "<figure", attributes, "><img class=\"figure\" id=\"", f.id, "\" alt=\"", HtmlEscape(f.id),
      "\" src=\"data:image/svg+xml;base64,", util::Base64Encode(svg), "\"><figcaption>", f.caption,
      " Files: <a href=\"", f.base, ".svg\">SVG</a>, <a href=\"", f.base,
      ".png\">PNG</a>, source <a href=\"", f.source, "\">", HtmlEscape(f.source),
      "</a>; made by <code>", HtmlEscape(command), "</code>.</figcaption></figure>\n");
}

std::string OptionalFixed(const std::optional<double>& v, int decimals) {
  return v.has_value() ? Fixed(*v, decimals) : "&ndash;";
}

// A continuous-action environment's table: distances to the teacher's actions, no percentages.
std::string ContinuousResultsTable(const EnvResults& e) {
  std::vector<std::vector<std::string>> rows;
  for (const AgentResult& a : e.agents) {
    rows.push_back({HtmlEscape(a.label), Fixed(a.mean_return, 1), Fixed(a.std_return, 1),
                    Fixed(a.min_return, 0), Fixed(a.max_return, 0), OptionalFixed(a.action_mae, 4),
                    OptionalFixed(a.action_r_squared, 3), OptionalFixed(a.train_mae, 4),
                    OptionalFixed(a.train_r_squared, 3),
                    a.n_leaves > 0 ? std::to_string(a.n_leaves) : "&ndash;",
                    a.n_leaves > 0 ? std::to_string(a.depth) : "&ndash;", FitTime(a)});
  }
  return HtmlTable({"agent", "mean return", "std", "min", "max", "action MAE (on-policy)",
                    "R² (on-policy)", "train MAE", "train R²", "leaves", "depth", "fit time"},
                   rows, {false, true, true, true, true, true, true, true, true, true, true, true});
}

std::string ResultsTable(const EnvResults& e, const EnvPlan& env) {
  if (env.continuous) return ContinuousResultsTable(e);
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

// The reference pipeline's wall time beside this run's, saying what differs when this run did
// other work than the reference's (a teacher, behaviour-cloned trees of depth 1-4 and a logistic
// regression per environment).
std::string WallTimeComparison(const ReportInput& input, double reference_seconds) {
  int reference_envs = 0, students = 0, other_method = 0, other_depth = 0;
  std::vector<std::string> methods;  // the methods other than behaviour cloning, in order
  for (const EnvResults& e : input.envs) {
    if (FindReferenceRun(e.env_id) != nullptr) ++reference_envs;
    for (const AgentResult& a : e.agents) {
      if (a.name == "teacher") continue;
      ++students;
      if (a.max_depth > 4) ++other_depth;
      if (a.method == "bc") continue;
      ++other_method;
      if (std::find(methods.begin(), methods.end(), a.method) == methods.end()) {
        methods.push_back(a.method);
      }
    }
  }
  const int reference_students = kReferenceStudentsPerEnv * reference_envs;
  const bool same_work = reference_envs == static_cast<int>(input.envs.size()) &&
                         students == reference_students && other_method == 0 && other_depth == 0;
  const std::string times =
      absl::StrCat("That pipeline took ", Fixed(reference_seconds, 0),
                   " s for these environments; this one took ", Fixed(input.wall_seconds, 1), " s");
  if (same_work) return absl::StrCat(times, " for the same work.");
  std::string differs = absl::StrCat(" fitting ", students, " students where the reference fitted ",
                                     reference_students);
  if (other_method > 0) {
    std::vector<std::string> names;
    for (const std::string& m : methods) names.push_back(HtmlEscape(MethodName(m)));
    absl::StrAppend(&differs, ", ", other_method, " of them by ", absl::StrJoin(names, " or "),
                    ", which roll out and evaluate many times where behaviour cloning fits once");
  }
  if (other_depth > 0) absl::StrAppend(&differs, ", ", other_depth, " deeper than 4");
  if (reference_envs < static_cast<int>(input.envs.size())) {
    absl::StrAppend(&differs, ", over ", input.envs.size(), " environments of which the reference ",
                    "covers ", reference_envs);
  }
  return absl::StrCat(times, differs, ": the two times measure different work and do not compare.");
}

// Ours against the reference pipeline, for the paper's agents of the environments it covers.
std::string ReferenceTable(const ReportInput& input) {
  std::vector<std::vector<std::string>> rows;
  double reference_seconds = 0.0;
  for (const EnvResults& e : input.envs) {
    const ReferenceRun* ref = FindReferenceRun(e.env_id);
    if (ref == nullptr) continue;
    reference_seconds += ref->seconds;
    std::vector<std::string> row = {HtmlEscape(e.env_id)};
    for (size_t i = 0; i < kPaperAgents.size(); ++i) {
      const AgentResult* a = e.Find(kPaperAgents[i]);
      row.push_back(absl::StrCat(a == nullptr ? "&ndash;" : Fixed(a->mean_return, 1), " / ",
                                 Fixed(ref->returns[i], 1)));
    }
    rows.push_back(std::move(row));
  }
  if (rows.empty()) return "";
  return absl::StrCat("<h2>Against the reference pipeline</h2>\n<p>Mean return, ours / ",
                      kReferenceDescription, ". ", WallTimeComparison(input, reference_seconds),
                      "</p>\n",
                      HtmlTable({"environment", "PPO teacher", "tree d1", "tree d2", "tree d3",
                                 "tree d4", "logistic regression"},
                                rows, {false, true, true, true, true, true, true}));
}

// "tree d3: 498.0 (0.4% below the teacher; within 5%, within 2%)"; a student that beats its
// teacher is "0.3% above the teacher" (never a negative "below").
std::string GapToTeacher(const AgentResult* a, const AgentResult* teacher) {
  if (a == nullptr || teacher == nullptr) return "&ndash;";
  const double g = (teacher->mean_return - a->mean_return) / std::abs(teacher->mean_return);
  const std::string gap = Fixed(100.0 * std::abs(g), 1);
  const bool above = g < 0.0 && gap != "0.0";
  return absl::StrCat(HtmlEscape(a->label), ": ", Fixed(a->mean_return, 1), " (", gap,
                      above ? "% above the teacher; " : "% below the teacher; ",
                      g <= 0.05 ? "within 5%" : "not within 5%", g <= 0.02 ? ", within 2%" : "",
                      ")");
}

// The quality targets: depth-3 trees near their teacher, small trees that solve the task.
std::string TargetsTable(const ReportInput& input, const ReportPlan& plan) {
  std::vector<std::vector<std::string>> rows;
  for (size_t i = 0; i < input.envs.size(); ++i) {
    const EnvResults& e = input.envs[i];
    const AgentResult* d2 = BestTreeOfDepth(e, 2);
    const EnvPlan& env = plan.envs[i];
    rows.push_back(
        {HtmlEscape(e.env_id), GapToTeacher(BestTreeOfDepth(e, 3), e.Find("teacher")),
         d2 == nullptr
             ? "&ndash;"
             : absl::StrCat(HtmlEscape(d2->label), ": ", Fixed(d2->mean_return, 1),
                            !env.has_reward_threshold                 ? " (no solved threshold)"
                            : d2->mean_return >= env.reward_threshold ? " (solves it)"
                                                                      : " (does not solve it)")});
  }
  return absl::StrCat(
      "<h2>Targets</h2>\n<p>The best depth-3 tree against its teacher (the paper's sweet spot), "
      "and the best depth-2 tree against the solved threshold.</p>\n",
      HtmlTable({"environment", "best depth-3 tree", "best depth-2 tree"}, rows));
}

// Mean return of the paper's agents per environment; the columns are the first environment's.
// With discrete and continuous environments mixed ("logistic regression" beside "linear
// regression"), the columns are every label in order of first appearance, "&ndash;" where an
// environment has no such agent.
std::string SummaryTable(const ReportInput& input) {
  std::vector<std::string> labels;
  for (const EnvResults& e : input.envs) {
    for (const AgentResult* a : PaperAgents(e)) {
      if (std::find(labels.begin(), labels.end(), a->label) == labels.end()) {
        labels.push_back(a->label);
      }
    }
  }
  std::vector<std::string> header = {"environment"};
  std::vector<bool> numeric = {false};
  for (const std::string& label : labels) {
    header.push_back(label);
    numeric.push_back(true);
  }
  std::vector<std::vector<std::string>> rows;
  for (const EnvResults& e : input.envs) {
    const std::vector<const AgentResult*> paper = PaperAgents(e);
    std::vector<std::string> row = {
        absl::StrCat("<a href=\"#", EnvSlug(e.env_id), "\">", HtmlEscape(e.env_id), "</a>")};
    for (const std::string& label : labels) {
      auto a = std::find_if(paper.begin(), paper.end(),
                            [&](const AgentResult* p) { return p->label == label; });
      row.push_back(a == paper.end() ? "&ndash;"
                                     : absl::StrCat(Fixed((*a)->mean_return, 1), " &plusmn; ",
                                                    Fixed((*a)->std_return, 1)));
    }
    rows.push_back(std::move(row));
  }
  return HtmlTable(header, rows, numeric);
}

// Per method, the smallest depth whose tree reaches the solved threshold; then the smallest
// solving tree overall.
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
  const AgentResult* s = SmallestSolving(e, threshold);
  absl::StrAppend(&html, "<p class=\"smallest\">Smallest tree that solves ", HtmlEscape(e.env_id),
                  " (mean return &ge; ", util::ShortestDouble(threshold), "): ",
                  s == nullptr ? "none of these"
                               : absl::StrCat("<b>", HtmlEscape(s->label), "</b>, ", s->n_leaves,
                                              " leaves, ", Fixed(s->mean_return, 1)),
                  ".</p>\n");
  return html;
}

std::string WeightsTable(const LogRegWeights& w) {
  std::vector<std::vector<std::string>> rows;
  for (size_t r = 0; r < w.logits.size(); ++r) {
    std::vector<std::string> row = {HtmlEscape(w.logits[r])};
    for (double v : w.weights[r]) row.push_back(Fixed(v, 4));
    rows.push_back(std::move(row));
  }
  std::vector<std::string> header = {w.row_header};
  for (const std::string& n : w.features) header.push_back(n);
  return HtmlTable(header, rows, std::vector<bool>(header.size(), true));
}

std::string OptionalReturn(const std::optional<double>& v) {
  return v.has_value() ? Fixed(*v, 1) : "&ndash;";
}

// The "Return tuning" table, then each tuned tree beside its start (two figures side by side; the
// page's stylesheet is left alone so that reports without tuned trees keep their bytes).
std::string TuningSection(const EnvPlan& env, const std::string& command,
                          const std::map<std::string, std::string>& svgs) {
  const TuningTable& table = *env.tuning;
  std::vector<std::vector<std::string>> rows;
  for (const TuningRow& r : table.rows) {
    rows.push_back({HtmlEscape(r.label), std::to_string(r.max_depth), HtmlEscape(r.start),
                    OptionalReturn(r.start_search_return), OptionalReturn(r.search_return),
                    Fixed(r.evaluation_return, 1), OptionalReturn(r.gap),
                    OptionalReturn(r.bc_evaluation_return)});
  }
  // The start, the search-set returns, the tuned tree's evaluation and gap, then the bc tree's
  // evaluation to compare with (the caption says which seeds each is on).
  std::string html =
      absl::StrCat("<h3>Return tuning</h3>\n<p class=\"tuning\">", table.caption, "</p>\n",
                   HtmlTable({"tuned tree", "max depth", "start", "start (search)", "search",
                              "evaluation", "gap (search - evaluation)", "bc tree (evaluation)"},
                             rows, {false, true, false, true, true, true, true, true}));
  auto svg_of = [&](const PlannedFigure& f) {
    auto svg = svgs.find(f.base + ".svg");
    assert(svg != svgs.end());
    return svg == svgs.end() ? std::string() : svg->second;
  };
  constexpr char kSide[] = " class=\"tree\" style=\"flex: 1 1 0; min-width: 0; margin: 0\"";
  for (size_t i = 0; i < env.figures.size(); ++i) {
    const PlannedFigure& start = env.figures[i];
    if (start.kind != FigureKind::kTuneStart) continue;
    // Invariant (EnvPlan::figures): the tuned tree's figure follows its start's.
    assert(i + 1 < env.figures.size() && env.figures[i + 1].kind == FigureKind::kTunedTree);
    if (i + 1 >= env.figures.size()) break;
    const PlannedFigure& tuned = env.figures[i + 1];
    absl::StrAppend(&html,
                    "<div class=\"tune-pair\" style=\"display: flex; gap: 1.5em; align-items: "
                    "flex-start; margin: 1.5em 0\">\n",
                    FigureHtml(start, svg_of(start), command, kSide),
                    FigureHtml(tuned, svg_of(tuned), command, kSide), "</div>\n");
  }
  return html;
}

std::string RulesHtml(const EnvPlan& env) {
  std::string html;
  for (const PlannedTree& t : env.trees) {
    absl::StrAppend(&html, "<details><summary>", HtmlEscape(t.label), " (", t.leaves,
                    " leaves): <a href=\"", HtmlEscape(t.rules_text.path),
                    "\">text</a>, <a href=\"", HtmlEscape(t.rules_json.path),
                    "\">JSON</a></summary><pre>", HtmlEscape(t.rules_text.content),
                    "</pre><details><summary>rules JSON</summary><pre>",
                    HtmlEscape(t.rules_json.content), "</pre></details></details>\n");
  }
  return html;
}

std::string EnvIntro(const EnvResults& e, const EnvPlan& env) {
  const std::string evaluated =
      env.episodes.uniform()
          ? absl::StrCat("Every agent evaluated over ", env.episodes.most, " episodes")
          : absl::StrCat("Agents evaluated over ", EpisodesText(env.episodes));
  const std::string closeness =
      env.continuous
          ? "; the teacher's actions are real numbers, so a student is compared with them by "
            "distance, not agreement: action MAE is the mean absolute difference between the "
            "student's and the teacher's action (both clipped to the action box, in the action's "
            "units) on the states the student visits, R&sup2; how much of the teacher's action "
            "variance there the student's actions explain (1 perfect, 0 no better than the "
            "teacher's mean action); train MAE and R&sup2; the same on the training dataset"
          : "; fidelity is the fraction of the states a student visits on which it takes the "
            "teacher's action";
  return absl::StrCat(
      "<p>Teacher: ",
      e.teacher_source.empty()
          ? absl::StrCat(env.continuous ? "Gaussian PPO" : "PPO", " trained for ",
                         e.teacher_timesteps, " environment steps")
          : HtmlEscape(e.teacher_source),
      ". Students: fitted on ", e.dataset_rows, " (observation, teacher action) pairs. ", evaluated,
      closeness, ". ",
      env.has_reward_threshold
          ? absl::StrCat("Solved threshold: ", util::ShortestDouble(env.reward_threshold), ".")
          : std::string("No solved threshold (Gymnasium registers none)."),
      "</p>\n");
}

std::string EnvSection(const EnvResults& e, const EnvPlan& env, const std::string& command,
                       const std::map<std::string, std::string>& svgs) {
  std::string html = absl::StrCat("<section id=\"", env.slug, "\">\n<h2>", HtmlEscape(e.env_id),
                                  "</h2>\n", EnvIntro(e, env), ResultsTable(e, env));
  for (const PlannedFigure& f : env.figures) {
    // The tuning section shows these, beside each other, after the table.
    if (f.kind == FigureKind::kTuneStart || f.kind == FigureKind::kTunedTree) continue;
    auto svg = svgs.find(f.base + ".svg");
    assert(svg != svgs.end());
    // A tree's picture at its own size, one per row, scrolled sideways when wider than the page:
    // scaled to the page width a depth-3 tree's text shrinks to 6-7 px.
    absl::StrAppend(&html, FigureHtml(f, svg == svgs.end() ? "" : svg->second, command,
                                      f.drawn_by_dot() ? " class=\"tree\"" : ""));
    // Invariant: PlanEnv adds a kLogRegWeights figure exactly when it sets env.logreg.
    if (f.kind == FigureKind::kLogRegWeights) absl::StrAppend(&html, WeightsTable(*env.logreg));
    if (f.kind == FigureKind::kFrontier && env.has_reward_threshold) {
      absl::StrAppend(&html, FrontierTable(e, env.reward_threshold));
    }
  }
  if (env.tuning.has_value()) absl::StrAppend(&html, TuningSection(env, command, svgs));
  absl::StrAppend(&html, "<h3>Rules of every tree</h3>\n", RulesHtml(env), "</section>\n");
  return html;
}

std::string PageHead(const ReportInput& input, const ReportPlan& plan) {
  const std::string summary = plan.summary_episodes.agents == 0
                                  ? "Summary: mean return &plusmn; std"
                                  : absl::StrCat("Summary: mean return &plusmn; std over ",
                                                 EpisodesText(plan.summary_episodes));
  return absl::StrCat(
      "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>",
      HtmlEscape(input.title), "</title>\n<style>", kStyle, "</style>\n</head>\n<body>\n<h1>",
      HtmlEscape(input.title), "</h1>\n<p class=\"meta\">Made by <code>", HtmlEscape(plan.command),
      "</code> (seed ", input.seed, ", pipeline wall time ", Fixed(input.wall_seconds, 1),
      " s). The same figures as files: <a href=\"results.json\">results.json</a>, <a "
      "href=\"results.csv\">results.csv</a>, <code>figures/</code> (SVG, PNG and the gnuplot / DOT "
      "sources) and <code>rules/</code> (every tree as JSON and text; in xrld's report every "
      "classification tree and logistic regression also as ONNX and C99 source).</p>\n<h2>",
      summary, "</h2>\n");
}

}  // namespace

std::string ReportPage(const ReportInput& input, const ReportPlan& plan,
                       const std::map<std::string, std::string>& svgs) {
  assert(plan.envs.size() == input.envs.size());
  std::string html = absl::StrCat(PageHead(input, plan), SummaryTable(input),
                                  TargetsTable(input, plan), ReferenceTable(input));
  for (size_t i = 0; i < input.envs.size(); ++i) {
    absl::StrAppend(&html, EnvSection(input.envs[i], plan.envs[i], plan.command, svgs));
  }
  absl::StrAppend(&html, "<script>", kFigureCheck, "</script>\n</body>\n</html>\n");
  return html;
}

}  // namespace xrl::report
