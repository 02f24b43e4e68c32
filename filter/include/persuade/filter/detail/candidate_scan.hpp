#pragma once
// The bilateral solver's candidate test, exposed for its tests: which
// grid-sorted points lie within the lists' reach of a query point.
#include <cstddef>
#include <vector>

#include <Eigen/Core>

namespace persuade::filter::detail {

/// Float copies of grid-sorted positions (x, y, z interleaved in `xyz`),
/// relative to `origin` like the kernel's. The lists reach 5 % beyond the
/// kernel's radius, far more than float rounding moves the test, so the
/// kernel sees every true neighbour.
struct SortedPoints {
  std::vector<float> x, y, z;
  SortedPoints(const std::vector<double>& xyz, const Eigen::RowVector3d& origin);
};

/// Writes to out[found..] the points t in [begin, end), t != self, with
/// |p_t − q|² < reach2, in ascending order; returns the new count. `out`
/// must have room for (end − begin) + 8 more entries (the vector path
/// stores 8 at a time). Uses AVX2 when the CPU has it.
std::size_t collect_candidates(const SortedPoints& p, int begin, int end, const float q[3],
                               float reach2, int self, int* out, std::size_t found);
/// The same without vector instructions (the fallback, and its reference).
std::size_t collect_candidates_scalar(const SortedPoints& p, int begin, int end, const float q[3],
                                      float reach2, int self, int* out, std::size_t found);

}  // namespace persuade::filter::detail
