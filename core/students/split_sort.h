// The sort scikit-learn 1.2's splitter applies to a node's rows before scanning a feature
// (sort() in sklearn/tree/_splitter.pyx): an introsort with a median-of-three pivot and a
// three-way partition, falling back to heapsort below depth 2 * floor(log2 n). It is not stable,
// and the order it leaves equal values in is the order the split search then adds rows to its
// running sums in, so trees match scikit-learn's to the last bit only with this sort applied to
// the same row order.
#ifndef XRL_CORE_STUDENTS_SPLIT_SORT_H_
#define XRL_CORE_STUDENTS_SPLIT_SORT_H_

#include <span>

namespace xrl::students {

// Sorts `values` ascending and applies the same permutation to `rows`, exactly as scikit-learn
// does. Precondition: equal lengths; no NaN.
void SplitSort(std::span<float> values, std::span<int> rows);

}  // namespace xrl::students

#endif  // XRL_CORE_STUDENTS_SPLIT_SORT_H_
