#include "core/students/split_sort.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <vector>

#include "core/random/pcg64.h"

namespace xrl::students {
namespace {

// Traced by hand through scikit-learn's introsort: the pivot is the median of 2, 2, 2; the
// three-way partition swaps the 1s forward, which leaves the 2s of rows 2 and 0 out of their
// original order (a stable sort would give 1 3 0 2 4).
TEST(SplitSortTest, EqualValuesEndInScikitLearnsOrder) {
  std::vector<float> values = {2, 1, 2, 1, 2};
  std::vector<int> rows = {0, 1, 2, 3, 4};
  SplitSort(values, rows);
  EXPECT_EQ(values, (std::vector<float>{1, 1, 2, 2, 2}));
  EXPECT_EQ(rows, (std::vector<int>{1, 3, 2, 0, 4}));
}

// Large inputs (some deep enough to need the heapsort fallback, such as many distinct values
// in a pattern that defeats the pivot) come out sorted, each row still next to its value.
TEST(SplitSortTest, SortsAndCarriesRowsAlong) {
  random::Pcg64 rng(3);
  for (int n : {0, 1, 2, 3, 17, 1000, 4096}) {
    for (int distinct : {1, 3, 1000000}) {
      std::vector<float> values(n);
      for (float& v : values) v = static_cast<float>(static_cast<int>(rng.Uniform(0, distinct)));
      const std::vector<float> original = values;
      std::vector<int> rows(n);
      std::iota(rows.begin(), rows.end(), 0);
      SplitSort(values, rows);
      EXPECT_TRUE(std::is_sorted(values.begin(), values.end())) << n << " " << distinct;
      std::vector<int> seen = rows;
      std::sort(seen.begin(), seen.end());
      for (int i = 0; i < n; ++i) {
        ASSERT_EQ(seen[i], i);
        ASSERT_EQ(values[i], original[rows[i]]);
      }
    }
  }
  // An organ-pipe sequence, a classic bad case for median-of-three pivots.
  std::vector<float> pipe;
  for (int i = 0; i < 2000; ++i) pipe.push_back(static_cast<float>(i < 1000 ? i : 1999 - i));
  std::vector<int> rows(pipe.size());
  std::iota(rows.begin(), rows.end(), 0);
  SplitSort(pipe, rows);
  EXPECT_TRUE(std::is_sorted(pipe.begin(), pipe.end()));
}

}  // namespace
}  // namespace xrl::students
