// The report's plots as gnuplot scripts.
//
// Why gnuplot: it is a long-maintained plotting program packaged by Debian (gnuplot-nox), renders
// SVG and PNG headless from a plain-text script with no runtime downloads, and gives the same
// bytes for the same script, so reports are reproducible. Vega-Lite would need Node.js on the
// server and a native canvas module for PNG output; matplotlib would need Python packages that
// this project cannot install (no PyPI).
#ifndef XRL_CORE_REPORT_CHARTS_H_
#define XRL_CORE_REPORT_CHARTS_H_

#include <optional>
#include <string>
#include <vector>

#include "core/report/policy_map.h"

namespace xrl::report {

// One bar per category, with optional error bars and a dashed horizontal reference line.
struct BarChart {
  std::string title;
  std::string y_label;
  std::vector<std::string> categories;
  std::vector<double> values;
  std::vector<double> errors;       // empty: no error bars; else one per category (half-length)
  std::vector<std::string> colors;  // "#rrggbb" per category; empty: one colour for all
  std::optional<double> reference;  // e.g. the environment's solved threshold
  std::string reference_label;
};

// Clustered bars: for each category (x), one bar per series.
struct GroupedBarChart {
  std::string title;
  std::string y_label;
  std::vector<std::string> categories;
  std::vector<std::string> series;
  std::vector<std::vector<double>> values;  // [series][category]
};

// Lines with points: one series per method, y against x, plus dashed horizontal references.
struct LineChart {
  std::string title;
  std::string x_label;
  std::string y_label;
  std::vector<std::string> series;
  std::vector<std::vector<double>> x;  // [series][point]
  std::vector<std::vector<double>> y;  // [series][point]
  std::vector<double> references;      // e.g. the teacher's return and the solved threshold
  std::vector<std::string> reference_labels;
};

// A gnuplot script that draws the chart to `svg_path` (720x420 px) and `png_path` (the same at
// twice the resolution). Paths are written as given (use absolute paths or run in their dir).
std::string GnuplotScript(const BarChart& chart, const std::string& svg_path,
                          const std::string& png_path);
std::string GnuplotScript(const GroupedBarChart& chart, const std::string& svg_path,
                          const std::string& png_path);
std::string GnuplotScript(const LineChart& chart, const std::string& svg_path,
                          const std::string& png_path);

// The policy map's panels side by side (up to three a row, 380x330 px each in the SVG): each
// agent's action as an image (discrete actions one colour each, continuous ones a diverging
// palette over the action box), the tree's split lines solid black and its trajectories dashed.
std::string GnuplotScript(const PolicyMap& map, const std::string& title,
                          const std::string& svg_path, const std::string& png_path);

// `s` as a double-quoted gnuplot string literal.
std::string GnuplotQuote(const std::string& s);

}  // namespace xrl::report

#endif  // XRL_CORE_REPORT_CHARTS_H_
