#include "persuade/filter/detail/candidate_scan.hpp"

#if defined(__x86_64__)
#include <immintrin.h>
#endif

namespace persuade::filter::detail {

SortedPoints::SortedPoints(const std::vector<double>& xyz, const Eigen::RowVector3d& origin) {
  const std::size_t n = xyz.size() / 3;
  // 8 more than needed: the vector path loads whole groups of 8 at a range's
  // end and masks the lanes past it.
  for (auto* c : {&x, &y, &z}) c->assign(n + 8, 0.0f);
#pragma omp parallel for
  for (std::size_t i = 0; i < n; ++i) {
    x[i] = static_cast<float>(xyz[3 * i] - origin[0]);
    y[i] = static_cast<float>(xyz[3 * i + 1] - origin[1]);
    z[i] = static_cast<float>(xyz[3 * i + 2] - origin[2]);
  }
}

// Branch-free: about a third of the tested points are kept, so a branch
// would mispredict constantly.
std::size_t collect_candidates_scalar(const SortedPoints& p, std::span<const IndexRange> ranges,
                                      const float q[3], float reach2, int self, int* out) {
  std::size_t found = 0;
  for (const IndexRange& range : ranges) {
    for (int t = range.begin; t < range.end; ++t) {
      const auto i = static_cast<std::size_t>(t);
      const float dx = p.x[i] - q[0], dy = p.y[i] - q[1], dz = p.z[i] - q[2];
      out[found] = t;
      found += static_cast<std::size_t>((dx * dx + dy * dy + dz * dz < reach2) & (t != self));
    }
  }
  return found;
}

namespace {

#if defined(__x86_64__)
// For each 8-bit mask, the lanes whose bit is set, first to last: the
// permutation that packs the kept indices to the front.
struct PackTable {
  alignas(32) int lanes[256][8];
  PackTable() {
    for (int mask = 0; mask < 256; ++mask) {
      int k = 0;
      for (int lane = 0; lane < 8; ++lane)
        if (mask & (1 << lane)) lanes[mask][k++] = lane;
      while (k < 8) lanes[mask][k++] = 0;
    }
  }
};
const PackTable kPackTable;

// The same, 8 points at a time: compare, then pack the kept indices with
// one permutation (AVX2 has no compress-store).
__attribute__((target("avx2"))) std::size_t collect_avx2(const SortedPoints& p,
                                                         std::span<const IndexRange> ranges,
                                                         const float q[3], float reach2, int self,
                                                         int* out) {
  const __m256 qx = _mm256_set1_ps(q[0]), qy = _mm256_set1_ps(q[1]), qz = _mm256_set1_ps(q[2]);
  const __m256 r2 = _mm256_set1_ps(reach2);
  const __m256i self_v = _mm256_set1_epi32(self), lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  std::size_t found = 0;
  for (const IndexRange& range : ranges) {
    for (int t = range.begin; t < range.end; t += 8) {
      const auto i = static_cast<std::size_t>(t);
      const __m256i index = _mm256_add_epi32(_mm256_set1_epi32(t), lane);
      const __m256 dx = _mm256_sub_ps(_mm256_loadu_ps(p.x.data() + i), qx);
      const __m256 dy = _mm256_sub_ps(_mm256_loadu_ps(p.y.data() + i), qy);
      const __m256 dz = _mm256_sub_ps(_mm256_loadu_ps(p.z.data() + i), qz);
      // The scalar path's operations in its order (no FMA), so both keep
      // the same points even at the boundary.
      const __m256 d2 = _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(dx, dx), _mm256_mul_ps(dy, dy)),
                                      _mm256_mul_ps(dz, dz));
      const int near = _mm256_movemask_ps(_mm256_cmp_ps(d2, r2, _CMP_LT_OQ));
      const int is_self =
          _mm256_movemask_ps(_mm256_castsi256_ps(_mm256_cmpeq_epi32(index, self_v)));
      const int left = range.end - t;
      const int in_range = left >= 8 ? 0xff : (1 << left) - 1;
      const int keep = near & ~is_self & in_range;
      const __m256i pack =
          _mm256_load_si256(reinterpret_cast<const __m256i*>(kPackTable.lanes[keep]));
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(out + found),
                          _mm256_permutevar8x32_epi32(index, pack));
      found += static_cast<std::size_t>(__builtin_popcount(static_cast<unsigned>(keep)));
    }
  }
  return found;
}

bool have_avx2() {
  static const bool yes = __builtin_cpu_supports("avx2");
  return yes;
}
#endif

}  // namespace

std::size_t collect_candidates(const SortedPoints& p, std::span<const IndexRange> ranges,
                               const float q[3], float reach2, int self, int* out) {
#if defined(__x86_64__)
  if (have_avx2()) return collect_avx2(p, ranges, q, reach2, self, out);
#endif
  return collect_candidates_scalar(p, ranges, q, reach2, self, out);
}

}  // namespace persuade::filter::detail
