#include "core/students/split_sort.h"

#include <cassert>
#include <cmath>
#include <utility>

namespace xrl::students {
namespace {

void Swap(float* v, int* r, long i, long j) {
  std::swap(v[i], v[j]);
  std::swap(r[i], r[j]);
}

// The median of the first, middle and last values (Bentley and McIlroy's selection).
float MedianOfThree(const float* v, long n) {
  const float a = v[0], b = v[n / 2], c = v[n - 1];
  if (a < b) {
    if (b < c) return b;
    return a < c ? c : a;
  }
  if (b < c) return a < c ? a : c;
  return b;
}

// Moves the largest of v[root]'s heap below it (within [root, end)) up, as in heapsort.
void SiftDown(float* v, int* r, long root, long end) {
  while (true) {
    const long child = 2 * root + 1;
    long largest = root;
    if (child < end && v[largest] < v[child]) largest = child;
    if (child + 1 < end && v[largest] < v[child + 1]) largest = child + 1;
    if (largest == root) return;
    Swap(v, r, root, largest);
    root = largest;
  }
}

void HeapSort(float* v, int* r, long n) {
  for (long start = (n - 2) / 2;; --start) {
    SiftDown(v, r, start, n);
    if (start == 0) break;
  }
  for (long end = n - 1; end > 0; --end) {
    Swap(v, r, 0, end);
    SiftDown(v, r, 0, end);
  }
}

void IntroSort(float* v, int* r, long n, long max_depth) {
  while (n > 1) {
    if (max_depth <= 0) {
      HeapSort(v, r, n);
      return;
    }
    --max_depth;
    const float pivot = MedianOfThree(v, n);
    // Three-way partition: [0, lo) < pivot, [lo, hi) == pivot, [hi, n) > pivot.
    long i = 0, lo = 0, hi = n;
    while (i < hi) {
      if (v[i] < pivot) {
        Swap(v, r, i++, lo++);
      } else if (v[i] > pivot) {
        Swap(v, r, i, --hi);
      } else {
        ++i;
      }
    }
    IntroSort(v, r, lo, max_depth);
    v += hi;
    r += hi;
    n -= hi;
  }
}

}  // namespace

void SplitSort(std::span<float> values, std::span<int> rows) {
  assert(values.size() == rows.size());
  const long n = static_cast<long>(values.size());
  if (n == 0) return;
  // scikit-learn's depth limit: twice its log2 (ln n / ln 2, truncated).
  const long max_depth = 2 * static_cast<long>(std::log(static_cast<double>(n)) / std::log(2.0));
  IntroSort(values.data(), rows.data(), n, max_depth);
}

}  // namespace xrl::students
