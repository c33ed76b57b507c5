#include "core/report/render.h"

#include <stdlib.h>

#include <filesystem>
#include <set>
#include <thread>

#include "absl/strings/str_cat.h"
#include "core/util/file_io.h"
#include "core/util/subprocess.h"

namespace xrl::report {
namespace {

bool Cancelled(const ReportOptions& options) {
  return options.cancel != nullptr && options.cancel->cancelled();
}

absl::Status CancelledStatus() { return absl::CancelledError("report build cancelled"); }

// A fresh directory under `parent`, removed (with its contents) when this object dies.
class ScratchDir {
 public:
  static absl::StatusOr<ScratchDir> Make(const std::string& parent) {
    std::string pattern = parent + "/xrl-report-XXXXXX";
    if (mkdtemp(pattern.data()) == nullptr) {
      return absl::InternalError(absl::StrCat("cannot create a scratch directory in ", parent));
    }
    return ScratchDir(std::move(pattern));
  }
  ScratchDir(ScratchDir&& other) noexcept : path_(std::move(other.path_)) { other.path_.clear(); }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  ~ScratchDir() {
    if (path_.empty()) return;
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  const std::string& path() const { return path_; }

 private:
  explicit ScratchDir(std::string path) : path_(std::move(path)) {}
  std::string path_;  // empty once moved from
};

// What the renderers are asked to do; paths are relative to the scratch directory.
struct RenderJobs {
  std::string charts;                // every chart's script, for one gnuplot run
  std::vector<std::string> dot_svg;  // every tree's DOT file: SVG (~4 ms a tree)
  std::vector<std::string> dot_png;  // the DOT files of tree figures only: PNG (~90 ms a tree)
};

RenderJobs JobsOf(const ReportPlan& plan) {
  RenderJobs jobs;
  std::set<std::string> drawn;  // DOT files already asked for as PNG (two figures may share one)
  for (const EnvPlan& env : plan.envs) {
    for (const PlannedFigure& f : env.figures) {
      if (f.drawn_by_dot()) {
        if (drawn.insert(f.source).second) jobs.dot_png.push_back(f.source);
      } else {
        absl::StrAppend(&jobs.charts, f.script);
      }
    }
    for (const PlannedTree& t : env.trees) jobs.dot_svg.push_back(t.dot.path);
  }
  return jobs;
}

// Every source file under its report path, and charts.gp.
absl::Status WriteSources(const ReportPlan& plan, const RenderJobs& jobs, const std::string& dir) {
  // Invariant: every path is relative and made of plain names (PlanReport refuses agent names
  // that are not), so nothing is written outside `dir`.
  std::vector<ReportFile> files = SourceFiles(plan);
  files.push_back({"charts.gp", jobs.charts});
  for (const ReportFile& f : files) {
    const std::string path = absl::StrCat(dir, "/", f.path);
    std::error_code ec;
    std::filesystem::create_directories(std::filesystem::path(path).parent_path(), ec);
    if (ec) return absl::InternalError(absl::StrCat("cannot create the directory of ", path));
    if (absl::Status s = util::WriteFileAtomically(path, f.content); !s.ok()) return s;
  }
  return absl::OkStatus();
}

// dot -O names its output after the input: figures/x.dot -> figures/x.dot.svg.
absl::Status RunDot(const RenderJobs& jobs, const ReportOptions& options, const std::string& dir) {
  const std::pair<const char*, const std::vector<std::string>*> runs[] = {{"-Tsvg", &jobs.dot_svg},
                                                                          {"-Tpng", &jobs.dot_png}};
  for (const auto& [format, inputs] : runs) {
    if (inputs->empty()) continue;
    if (Cancelled(options)) return CancelledStatus();
    std::vector<std::string> argv = {options.dot, format, "-O"};
    argv.insert(argv.end(), inputs->begin(), inputs->end());
    if (absl::Status s = util::RunProgram(argv, dir, dir + "/dot.log"); !s.ok()) return s;
  }
  return absl::OkStatus();
}

// gnuplot and dot side by side; CancelledError wins over the renderers' own errors.
absl::Status RunRenderers(const RenderJobs& jobs, const ReportOptions& options,
                          const std::string& dir) {
  if (Cancelled(options)) return CancelledStatus();
  absl::Status plotted;
  absl::Status drawn;
  {
    std::jthread plotter;  // joins when the block ends, however it ends
    if (!jobs.charts.empty()) {
      plotter = std::jthread([&] {
        plotted = util::RunProgram({options.gnuplot, "charts.gp"}, dir, dir + "/gnuplot.log");
      });
    }
    drawn = RunDot(jobs, options, dir);
  }
  if (Cancelled(options)) return CancelledStatus();
  if (!plotted.ok()) {
    return absl::Status(
        plotted.code(),
        absl::StrCat("plotting with gnuplot (Debian package gnuplot-nox): ", plotted.message()));
  }
  if (!drawn.ok()) {
    return absl::Status(drawn.code(),
                        absl::StrCat("drawing trees with Graphviz dot (Debian package graphviz): ",
                                     drawn.message()));
  }
  return absl::OkStatus();
}

// The rendered pictures under their report paths.
absl::StatusOr<std::vector<ReportFile>> CollectPictures(const ReportPlan& plan,
                                                        const std::string& dir) {
  // Invariant: the same loops, in the same order, as ReportPaths' pictures.
  std::vector<ReportFile> pictures;
  for (const EnvPlan& env : plan.envs) {
    std::set<std::string> shown;
    for (const PlannedFigure& f : env.figures) {
      if (!shown.insert(f.base).second) continue;  // a picture an earlier figure shows
      for (const char* ext : {".svg", ".png"}) {
        const std::string from = (f.drawn_by_dot() ? f.source : f.base) + ext;
        absl::StatusOr<std::string> bytes = util::ReadFile(absl::StrCat(dir, "/", from));
        if (!bytes.ok()) return absl::InternalError(absl::StrCat("renderer wrote no ", from));
        pictures.push_back({f.base + ext, *std::move(bytes)});
      }
    }
    // Pictures of the trees no figure shows are files only, SVG only.
    for (const PlannedTree& t : env.trees) {
      if (shown.contains(t.base)) continue;
      const std::string from = t.dot.path + ".svg";
      absl::StatusOr<std::string> bytes = util::ReadFile(absl::StrCat(dir, "/", from));
      if (!bytes.ok()) return absl::InternalError(absl::StrCat("dot wrote no ", from));
      pictures.push_back({t.base + ".svg", *std::move(bytes)});
    }
  }
  return pictures;
}

}  // namespace

absl::StatusOr<std::vector<ReportFile>> RenderFigures(const ReportPlan& plan,
                                                      const ReportOptions& options) {
  if (Cancelled(options)) return CancelledStatus();
  absl::StatusOr<ScratchDir> scratch = ScratchDir::Make(options.tmp_dir);
  if (!scratch.ok()) return scratch.status();
  const RenderJobs jobs = JobsOf(plan);
  if (absl::Status s = WriteSources(plan, jobs, scratch->path()); !s.ok()) return s;
  if (absl::Status s = RunRenderers(jobs, options, scratch->path()); !s.ok()) return s;
  return CollectPictures(plan, scratch->path());
}

}  // namespace xrl::report
