#include "core/report/charts.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "core/util/shortest_double.h"

namespace xrl::report {
namespace {

constexpr char kDefaultColor[] = "#4c72b0";

std::string Num(double v) { return util::ShortestDouble(v); }

// Terminal set-up shared by both outputs; `plot_commands` is drawn once per output.
// `width` x `height`: the SVG's size in px (the PNG has twice as many each way).
std::string Render(const std::string& body, const std::string& plot_commands,
                   const std::string& svg_path, const std::string& png_path, int width = 720,
                   int height = 420) {
  std::string s = "reset\n";
  absl::StrAppend(&s, body);
  absl::StrAppend(&s, "set terminal svg size ", width, ",", height,
                  " font 'DejaVu Sans,12' background rgb 'white' noenhanced\n", "set output ",
                  GnuplotQuote(svg_path), "\n", plot_commands, "set terminal pngcairo size ",
                  2 * width, ",", 2 * height,
                  " font 'DejaVu Sans,22' linewidth 2 background rgb 'white' noenhanced\n",
                  "set output ", GnuplotQuote(png_path), "\n", plot_commands, "unset output\n");
  return s;
}

// The y range [lo, hi] covering every value (with its error), the reference and zero, padded.
std::pair<double, double> YRange(const std::vector<double>& values,
                                 const std::vector<double>& errors,
                                 const std::optional<double>& reference) {
  double lo = 0.0, hi = 0.0;
  for (size_t i = 0; i < values.size(); ++i) {
    const double e = i < errors.size() ? std::abs(errors[i]) : 0.0;
    lo = std::min(lo, values[i] - e);
    hi = std::max(hi, values[i] + e);
  }
  if (reference.has_value()) {
    lo = std::min(lo, *reference);
    hi = std::max(hi, *reference);
  }
  const double pad = std::max(1e-9, 0.08 * (hi - lo));
  return {lo < 0 ? lo - pad : 0.0, hi > 0 ? hi + pad : 0.0 + (lo < 0 ? 0.0 : pad)};
}

std::string Common(const std::string& title, const std::string& y_label) {
  return absl::StrCat("set title ", GnuplotQuote(title), "\n", "set ylabel ", GnuplotQuote(y_label),
                      "\n",
                      "set style fill solid 0.85 border rgb '#333333'\n"
                      "set grid ytics lc rgb '#dddddd'\n"
                      "set border 3\n"
                      "set xtics nomirror rotate by -25 left offset -0.5,0\n"
                      "set ytics nomirror\n"
                      "set bmargin 6\n");
}

}  // namespace

std::string GnuplotQuote(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (c == '\n') {
      out += "\\n";
      continue;
    }
    out += c;
  }
  return out + "\"";
}

std::string GnuplotScript(const BarChart& chart, const std::string& svg_path,
                          const std::string& png_path) {
  std::string body = "$bars << EOD\n";
  for (size_t i = 0; i < chart.categories.size(); ++i) {
    const std::string color = i < chart.colors.size() ? chart.colors[i] : kDefaultColor;
    const double error = i < chart.errors.size() ? chart.errors[i] : 0.0;
    // Columns: label, value, error, colour as 0xRRGGBB.
    absl::StrAppend(&body, GnuplotQuote(chart.categories[i]), " ", Num(chart.values[i]), " ",
                    Num(error), " ", std::stoul(color.substr(1), nullptr, 16), "\n");
  }
  absl::StrAppend(&body, "EOD\n", Common(chart.title, chart.y_label));
  const auto [lo, hi] = YRange(chart.values, chart.errors, chart.reference);
  const int n = static_cast<int>(chart.categories.size());
  absl::StrAppend(&body, "set key off\nset boxwidth 0.7\n", "set xrange [-0.6:", n - 1, ".6]\n",
                  "set yrange [", Num(lo), ":", Num(hi), "]\n");
  if (chart.reference.has_value()) {
    absl::StrAppend(&body, "set arrow 1 from graph 0, first ", Num(*chart.reference),
                    " to graph 1, first ", Num(*chart.reference),
                    " nohead lw 2 dt 2 lc rgb '#c44e52' front\n", "set label 1 ",
                    GnuplotQuote(chart.reference_label), " at graph 0.99, first ",
                    Num(*chart.reference), " right offset 0,0.7 tc rgb '#c44e52' front\n");
  }
  std::string plot = "plot $bars using 0:2:4:xtic(1) with boxes lc rgb variable";
  if (!chart.errors.empty()) {
    absl::StrAppend(&plot, ", $bars using 0:2:3 with yerrorbars lc rgb '#222222' pt 7 ps 0.3");
  }
  absl::StrAppend(&plot, "\n");
  return Render(body, plot, svg_path, png_path);
}

std::string GnuplotScript(const GroupedBarChart& chart, const std::string& svg_path,
                          const std::string& png_path) {
  std::string body = "$groups << EOD\n\"category\"";
  for (const std::string& s : chart.series) absl::StrAppend(&body, " ", GnuplotQuote(s));
  absl::StrAppend(&body, "\n");
  std::vector<double> all;
  for (size_t c = 0; c < chart.categories.size(); ++c) {
    absl::StrAppend(&body, GnuplotQuote(chart.categories[c]));
    for (size_t s = 0; s < chart.series.size(); ++s) {
      absl::StrAppend(&body, " ", Num(chart.values[s][c]));
      all.push_back(chart.values[s][c]);
    }
    absl::StrAppend(&body, "\n");
  }
  absl::StrAppend(&body, "EOD\n", Common(chart.title, chart.y_label));
  const auto [lo, hi] = YRange(all, {}, std::nullopt);
  absl::StrAppend(&body,
                  "set style data histograms\n"
                  "set style histogram clustered gap 1\n"
                  "set boxwidth 0.9\n"
                  // Below the plot: inside it the key covers the tallest bars.
                  "set key below horizontal box\n"
                  "set xzeroaxis lt -1\n",
                  "set yrange [", Num(lo), ":", Num(hi), "]\n");
  const std::string plot = absl::StrCat("plot for [i=2:", chart.series.size() + 1,
                                        "] $groups using i:xtic(1) title columnheader(i)\n");
  return Render(body, plot, svg_path, png_path);
}

std::string GnuplotScript(const LineChart& chart, const std::string& svg_path,
                          const std::string& png_path) {
  std::string body;
  std::vector<double> all_y = chart.references;
  double x_lo = 0.0, x_hi = 1.0;
  bool first = true;
  for (size_t s = 0; s < chart.series.size(); ++s) {
    absl::StrAppend(&body, "$line", s, " << EOD\n");
    for (size_t i = 0; i < chart.x[s].size(); ++i) {
      absl::StrAppend(&body, Num(chart.x[s][i]), " ", Num(chart.y[s][i]), "\n");
      all_y.push_back(chart.y[s][i]);
      x_lo = first ? chart.x[s][i] : std::min(x_lo, chart.x[s][i]);
      x_hi = first ? chart.x[s][i] : std::max(x_hi, chart.x[s][i]);
      first = false;
    }
    absl::StrAppend(&body, "EOD\n");
  }
  double lo = all_y.empty() ? 0.0 : *std::min_element(all_y.begin(), all_y.end());
  double hi = all_y.empty() ? 1.0 : *std::max_element(all_y.begin(), all_y.end());
  const double pad = std::max(1.0, 0.08 * (hi - lo));
  absl::StrAppend(&body, "set title ", GnuplotQuote(chart.title), "\n", "set xlabel ",
                  GnuplotQuote(chart.x_label), "\n", "set ylabel ", GnuplotQuote(chart.y_label),
                  "\n",
                  "set grid lc rgb '#dddddd'\n"
                  "set border 3\nset xtics nomirror 1\nset ytics nomirror\n"
                  "set key bottom right opaque box\n",
                  "set xrange [", Num(x_lo - 0.3), ":", Num(x_hi + 0.3), "]\n", "set yrange [",
                  Num(lo - pad), ":", Num(hi + pad), "]\n");
  for (size_t r = 0; r < chart.references.size(); ++r) {
    const std::string y = Num(chart.references[r]);
    const std::string label = r < chart.reference_labels.size() ? chart.reference_labels[r] : "";
    absl::StrAppend(&body, "set arrow ", r + 1, " from graph 0, first ", y, " to graph 1, first ",
                    y, " nohead lw 1.5 dt 2 lc rgb '", r == 0 ? "#4c72b0" : "#c44e52", "' back\n",
                    "set label ", r + 1, " ", GnuplotQuote(label), " at graph 0.01, first ", y,
                    " left offset 0,0.7 tc rgb '", r == 0 ? "#4c72b0" : "#c44e52", "' front\n");
  }
  static constexpr const char* kColors[] = {"#55a868", "#8172b2", "#dd8452", "#937860", "#da8bc3"};
  std::string plot = "plot ";
  for (size_t s = 0; s < chart.series.size(); ++s) {
    absl::StrAppend(&plot, s == 0 ? "" : ", ", "$line", s, " using 1:2 with linespoints lw 2 pt ",
                    5 + 2 * s, " ps 1.2 lc rgb '", kColors[s % 5], "' title ",
                    GnuplotQuote(chart.series[s]));
  }
  absl::StrAppend(&plot, "\n");
  return Render(body, plot, svg_path, png_path);
}

std::string GnuplotScript(const PolicyMap& map, const std::string& title,
                          const std::string& svg_path, const std::string& png_path) {
  auto num = [](double v) { return absl::StrFormat("%.6g", v); };
  std::string body;
  for (size_t p = 0; p < map.panels.size(); ++p) {
    const PolicyMapPanel& panel = map.panels[p];
    absl::StrAppend(&body, "$map", p, " << EOD\n");
    for (int iy = 0; iy < map.ny; ++iy) {
      for (int ix = 0; ix < map.nx; ++ix) {
        const size_t i = static_cast<size_t>(iy) * map.nx + ix;
        absl::StrAppend(&body, ix == 0 ? "" : " ",
                        i < panel.values.size() ? num(panel.values[i]) : std::string("NaN"));
      }
      body += "\n";
    }
    body += "EOD\n";
    if (!panel.splits.empty()) {
      absl::StrAppend(&body, "$splits", p, " << EOD\n");
      for (const Segment& s : panel.splits) {
        absl::StrAppend(&body, num(s[0]), " ", num(s[1]), "\n", num(s[2]), " ", num(s[3]), "\n\n");
      }
      body += "EOD\n";
    }
    if (!panel.trajectories.empty()) {
      absl::StrAppend(&body, "$paths", p, " << EOD\n");
      for (const auto& line : panel.trajectories) {
        for (const auto& [x, y] : line) absl::StrAppend(&body, num(x), " ", num(y), "\n");
        body += "\n";
      }
      body += "EOD\n";
    }
  }
  const double dx = (map.x_high - map.x_low) / std::max(1, map.nx);
  const double dy = (map.y_high - map.y_low) / std::max(1, map.ny);
  // About four tics an axis, at 1, 2 or 5 times a power of ten (gnuplot's own choice crowds the
  // narrow panels).
  auto tic_step = [](double range) {
    const double raw = range / 4.0;
    const double power = std::pow(10.0, std::floor(std::log10(raw)));
    for (double f : {1.0, 2.0, 5.0}) {
      if (f * power >= raw) return f * power;
    }
    return 10.0 * power;
  };
  absl::StrAppend(&body, "set xtics ", num(tic_step(map.x_high - map.x_low)), "\n", "set ytics ",
                  num(tic_step(map.y_high - map.y_low)), "\n");
  absl::StrAppend(&body, "set xrange [", num(map.x_low), ":", num(map.x_high), "]\n",
                  "set yrange [", num(map.y_low), ":", num(map.y_high), "]\n", "set xlabel ",
                  GnuplotQuote(map.x_name), "\n", "set ylabel ", GnuplotQuote(map.y_name), "\n",
                  "set tics out nomirror\n", "unset key\n");
  std::string discrete_key;  // keyentry plot elements naming the discrete actions' colours
  if (map.action_names.empty()) {
    // A diverging palette, white at the middle of the action box.
    absl::StrAppend(&body, "set cbrange [", num(map.action_low), ":", num(map.action_high), "]\n",
                    "set palette defined (0 '#3b4cc0', 0.5 '#f7f7f7', 1 '#b40426')\n",
                    "set cblabel ", GnuplotQuote(map.action_name), "\n");
  } else {
    static constexpr const char* kColors[] = {"#4c72b0", "#e0e0e0", "#dd8452",
                                              "#55a868", "#8172b3", "#c44e52"};
    const int n = static_cast<int>(map.action_names.size());
    absl::StrAppend(&body, "set cbrange [-0.5:", num(n - 0.5), "]\n", "set palette maxcolors ", n,
                    "\nset palette defined (");
    for (int a = 0; a < n; ++a) {
      absl::StrAppend(&body, a == 0 ? "" : ", ", a, " '", kColors[a % 6], "'");
    }
    // The actions are named in a key under each panel instead of a colour bar.
    body += ")\nunset colorbox\nset key below vertical noautotitle\n";
    for (int a = 0; a < n; ++a) {
      absl::StrAppend(&discrete_key, ", keyentry with boxes fill solid 1.0 fc rgb '",
                      kColors[a % 6], "' title ", GnuplotQuote(map.action_names[a]));
    }
  }
  const int panels = static_cast<int>(map.panels.size());
  const int cols = std::max(1, std::min(panels, 3));
  const int rows = std::max(1, (panels + cols - 1) / cols);
  std::string plot =
      absl::StrCat("set multiplot layout ", rows, ",", cols, " title ", GnuplotQuote(title), "\n");
  for (int p = 0; p < panels; ++p) {
    const PolicyMapPanel& panel = map.panels[p];
    absl::StrAppend(&plot, "set title ", GnuplotQuote(panel.label), "\n", "plot $map", p,
                    " matrix using (", num(map.x_low), "+($1+0.5)*", num(dx), "):(", num(map.y_low),
                    "+($2+0.5)*", num(dy), "):3 with image notitle");
    if (!panel.splits.empty()) {
      absl::StrAppend(&plot, ", $splits", p, " using 1:2 with lines lc rgb 'black' lw 2 notitle");
    }
    if (!panel.trajectories.empty()) {
      absl::StrAppend(&plot, ", $paths", p,
                      " using 1:2 with lines lc rgb '#222222' lw 1 dt 2 notitle");
    }
    absl::StrAppend(&plot, discrete_key, "\n");
  }
  plot += "unset multiplot\n";
  const int key_height =
      map.action_names.empty() ? 0 : 18 * static_cast<int>(map.action_names.size());
  return Render(body, plot, svg_path, png_path, 380 * cols + 60, (330 + key_height) * rows + 50);
}

}  // namespace xrl::report
