#pragma once
// The bilateral solver's candidate test, exposed for its tests: which
// grid-sorted points lie within the lists' reach of a query point.
#include <cstddef>
#include <span>
#include <vector>

#include <Eigen/Core>

namespace persuade::filter::detail {

/// Float copies of grid-sorted positions (x, y, z interleaved in `xyz`),
/// relative to `origin` like the kernel's. The lists reach 5 % beyond the
/// kernel's radius, far more than float rounding moves the test, so the
/// kernel sees every true neighbour.
struct SortedPoints {
  std::vector<float> x, y, z;  ///< 8 entries longer than the points (zeros)
  SortedPoints(const std::vector<double>& xyz, const Eigen::RowVector3d& origin);
};

/// Grid-sorted positions [begin, end).
struct IndexRange {
  int begin, end;
};

/// Writes to out[0..] the points t of the ranges, t != self, with
/// |p_t − q|² < reach2, in order (ranges in the order given, each
/// ascending); returns how many. `out` must have room for the ranges' total
/// length + 8 (the vector path stores 8 at a time). Uses AVX2 when the CPU
/// has it.
std::size_t collect_candidates(const SortedPoints& p, std::span<const IndexRange> ranges,
                               const float q[3], float reach2, int self, int* out);
/// The same without vector instructions (the fallback, and its reference).
std::size_t collect_candidates_scalar(const SortedPoints& p, std::span<const IndexRange> ranges,
                                      const float q[3], float reach2, int self, int* out);

}  // namespace persuade::filter::detail
