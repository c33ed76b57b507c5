#include "core/report/paper_reference.h"

#include <gtest/gtest.h>

namespace xrl::report {
namespace {

TEST(PaperReferenceTest, KnowsThePapersEnvironmentsOnly) {
  const ReferenceRun* cartpole = FindReferenceRun("CartPole-v1");
  ASSERT_NE(cartpole, nullptr);
  EXPECT_EQ(cartpole->seconds, 47);
  EXPECT_EQ(cartpole->returns[0], 500.0);  // the teacher
  EXPECT_EQ(std::string(kPaperAgents[3]), "tree-d3");
  EXPECT_EQ(cartpole->returns[3], 499.5);
  EXPECT_EQ(FindReferenceRun("Pong-v5"), nullptr);

  EXPECT_EQ(PaperFigureNumber("CartPole-v1", PaperFigure::kReturns), 1);
  EXPECT_EQ(PaperFigureNumber("MountainCar-v0", PaperFigure::kTree), 6);
  EXPECT_EQ(PaperFigureNumber("Acrobot-v1", PaperFigure::kImportances), 8);
  EXPECT_EQ(PaperFigureNumber("Pong-v5", PaperFigure::kReturns), std::nullopt);
}

}  // namespace
}  // namespace xrl::report
