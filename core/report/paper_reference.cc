#include "core/report/paper_reference.h"

namespace xrl::report {
namespace {

constexpr ReferenceRun kReferenceRuns[] = {
    {"CartPole-v1", 47, {500.0, 202.0, 202.0, 499.5, 498.0, 500.0}},
    {"MountainCar-v0", 199, {-109.0, -120.3, -120.3, -107.6, -109.6, -172.5}},
    {"Acrobot-v1", 228, {-72.1, -85.2, -83.5, -83.5, -89.3, -74.9}},
};

// The paper numbers its figures in threes per environment: returns, importances, tree.
struct FigureBase {
  const char* env_id;
  int returns_figure;
};
constexpr FigureBase kFigureBases[] = {
    {"CartPole-v1", 1},
    {"MountainCar-v0", 4},
    {"Acrobot-v1", 7},
};

}  // namespace

const ReferenceRun* FindReferenceRun(std::string_view env_id) {
  for (const ReferenceRun& run : kReferenceRuns) {
    if (env_id == run.env_id) return &run;
  }
  return nullptr;
}

std::optional<int> PaperFigureNumber(std::string_view env_id, PaperFigure figure) {
  for (const FigureBase& base : kFigureBases) {
    if (env_id == base.env_id) return base.returns_figure + static_cast<int>(figure);
  }
  return std::nullopt;
}

}  // namespace xrl::report
