// Typed report inputs for the report tests, built from real fitted models.
#ifndef XRL_TESTS_CORE_REPORT_REPORT_FIXTURES_H_
#define XRL_TESTS_CORE_REPORT_REPORT_FIXTURES_H_

#include <string>

#include "core/report/report_input.h"
#include "core/students/tree.h"

namespace xrl::report::testing {

// An agent evaluated over `episodes` episodes with the given mean and std (min = max = mean).
AgentResult Agent(const std::string& name, const std::string& label, double mean, double std,
                  int episodes = 100);

// A CartPole report: the teacher, behaviour-cloning trees of depth 1 and 3 (FitCart on the
// reference dataset), and a logistic regression fitted on the dataset's first 200 rows. Every
// agent is evaluated over `episodes` episodes; the depth-3 tree solves the task, depth 1 does not.
ReportInput CartPoleInput(int episodes = 100);

// A CartPole stump built from nodes: "Pole Angular Velocity <= 0" -> push left, else right.
students::DecisionTree CartPoleStump();

// Adds DAgger trees to `e` (a CartPole environment): depth 1 (the stump, mean return 480, so the
// smallest solving tree) and depth 2 (FitCart, mean 490), each evaluated over `episodes`.
void AddDaggerTrees(EnvResults* e, int episodes = 100);

// Adds return-tuned trees to `e` (a CartPole environment), each evaluated over `episodes`:
// "tune-tree-d1" (the stump with its threshold moved to 0.1, mean return 476 on the evaluation
// seeds and 490 on the search set, so the smallest solving tree; its start, the stump, in
// e->tune_starts, with search return 210 in e->tune_start_search_returns) and "tune-tree-d2"
// (FitCart depth 2, evaluation 470, search 465; started from itself, no start search return
// recorded; no "tree-d2" in the fixture, so no behaviour-cloning evaluation return). Neither has
// a tune_start_kinds entry: both won from the imitation start.
void AddTunedTrees(EnvResults* e, int episodes = 100);

}  // namespace xrl::report::testing

#endif  // XRL_TESTS_CORE_REPORT_REPORT_FIXTURES_H_
