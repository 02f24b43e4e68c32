#include "persuade/filter/computed_map.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "persuade/core/error.hpp"
#include "persuade/filter/neighbors.hpp"

namespace persuade::filter {
namespace {

// Row-compressed centre-surround operator over the band's vertices
// (unknowns); vertices outside the band count in the averages' weights but
// hold x = 0, so they have no column.
struct Operator {
  std::vector<std::int64_t> offsets;
  std::vector<int> columns;
  std::vector<float> weights;

  void apply(const Eigen::VectorXd& x, Eigen::VectorXd& y) const {
    const auto rows = static_cast<Eigen::Index>(offsets.size()) - 1;
    y.resize(rows);
#pragma omp parallel for schedule(dynamic, 256)
    for (Eigen::Index i = 0; i < rows; ++i) {
      double sum = 0;
      for (std::int64_t e = offsets[static_cast<std::size_t>(i)];
           e < offsets[static_cast<std::size_t>(i) + 1]; ++e) {
        sum += weights[static_cast<std::size_t>(e)] * x[columns[static_cast<std::size_t>(e)]];
      }
      y[i] = sum;
    }
  }

  void apply_transpose(const Eigen::VectorXd& x, Eigen::VectorXd& y) const {
    const auto rows = static_cast<Eigen::Index>(offsets.size()) - 1;
    y = Eigen::VectorXd::Zero(rows);
    for (Eigen::Index i = 0; i < rows; ++i) {
      for (std::int64_t e = offsets[static_cast<std::size_t>(i)];
           e < offsets[static_cast<std::size_t>(i) + 1]; ++e) {
        y[columns[static_cast<std::size_t>(e)]] += weights[static_cast<std::size_t>(e)] * x[i];
      }
    }
  }
};

// Landweber iteration x ← x + ω Cᵀ(b − C x) from x = 0 with ω = 1/(‖C‖₁‖C‖∞)
// ≤ 1/‖C‖₂²: stable whatever C's spectrum (C is not symmetric and, cut at
// 2σ, not positive definite), and the iteration count is the
// regularisation: components with small singular values are barely touched.
Eigen::VectorXd landweber(const Operator& op, const Eigen::VectorXd& b, int iterations) {
  const auto rows = static_cast<Eigen::Index>(op.offsets.size()) - 1;
  Eigen::VectorXd row_sum = Eigen::VectorXd::Zero(rows), column_sum = Eigen::VectorXd::Zero(rows);
  for (Eigen::Index i = 0; i < rows; ++i) {
    for (std::int64_t e = op.offsets[static_cast<std::size_t>(i)];
         e < op.offsets[static_cast<std::size_t>(i) + 1]; ++e) {
      const double w = std::abs(op.weights[static_cast<std::size_t>(e)]);
      row_sum[i] += w;
      column_sum[op.columns[static_cast<std::size_t>(e)]] += w;
    }
  }
  const double bound = row_sum.maxCoeff() * column_sum.maxCoeff();
  const double omega = bound > 0 ? 1.0 / bound : 0.0;
  Eigen::VectorXd x = Eigen::VectorXd::Zero(b.size()), y, g;
  for (int it = 0; it < iterations; ++it) {
    op.apply(x, y);
    op.apply_transpose(b - y, g);
    x += omega * g;
  }
  return x;
}

Operator centre_surround(const Vertices& V, const std::vector<int>& unknowns,
                         const std::vector<int>& column_of, double sigma,
                         const ComputedMapOptions& o) {
  const double fine2 = 2 * sigma * 2 * sigma, coarse = 4 * sigma;
  const PointGrid grid(V, coarse);
  Operator op;
  std::vector<std::vector<std::pair<int, float>>> rows(unknowns.size());
  std::int64_t total = 0;
#pragma omp parallel for schedule(dynamic, 64) reduction(+ : total)
  for (std::size_t i = 0; i < unknowns.size(); ++i) {
    const int v = unknowns[i];
    const double q[3] = {V(v, 0), V(v, 1), V(v, 2)};
    double fine_sum = 0, coarse_sum = 0;
    std::vector<std::pair<int, double>> fine, wide;
    grid.for_each_within(q, coarse, [&](int p, double d2) {
      const double wc = std::exp(-d2 / (8 * sigma * sigma));
      coarse_sum += wc;
      const double wf = d2 < fine2 ? std::exp(-d2 / (2 * sigma * sigma)) : 0.0;
      fine_sum += wf;
      const int column = column_of[static_cast<std::size_t>(p)];
      if (column >= 0) {
        fine.emplace_back(column, wf);
        wide.emplace_back(column, wc);
      }
    });
    auto& row = rows[i];
    for (std::size_t k = 0; k < fine.size(); ++k) {
      row.emplace_back(fine[k].first, static_cast<float>(o.w1 * fine[k].second / fine_sum -
                                                         o.w2 * wide[k].second / coarse_sum));
    }
    total += static_cast<std::int64_t>(row.size());
  }
  if (total > o.max_weights) {
    throw InputError("computed curvature change map: the scale " + std::to_string(sigma) +
                     " needs " + std::to_string(total) + " weights (limit " +
                     std::to_string(o.max_weights) + "); use --map approx");
  }
  op.offsets.assign(rows.size() + 1, 0);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    op.offsets[i + 1] = op.offsets[i] + static_cast<std::int64_t>(rows[i].size());
  }
  op.columns.resize(static_cast<std::size_t>(total));
  op.weights.resize(static_cast<std::size_t>(total));
  for (std::size_t i = 0; i < rows.size(); ++i) {
    auto e = static_cast<std::size_t>(op.offsets[i]);
    for (const auto& [column, weight] : rows[i]) {
      op.columns[e] = column;
      op.weights[e++] = weight;
    }
  }
  return op;
}

}  // namespace

Eigen::VectorXd computed_curvature_change(const Mesh& mesh, const DistanceField& field,
                                          const ComputedMapOptions& o) {
  const Eigen::Index n = mesh.V.rows();
  std::vector<int> unknowns;
  std::vector<int> column_of(static_cast<std::size_t>(n), -1);
  for (Eigen::Index v = 0; v < n; ++v) {
    if (std::isfinite(field.dist[v])) {
      column_of[static_cast<std::size_t>(v)] = static_cast<int>(unknowns.size());
      unknowns.push_back(static_cast<int>(v));
    }
  }
  const auto m = static_cast<Eigen::Index>(unknowns.size());
  Eigen::VectorXd target(m);
  for (Eigen::Index i = 0; i < m; ++i) {
    const int v = unknowns[static_cast<std::size_t>(i)];
    target[i] = field.dist[v] < field.radius[v] ? 1.0 : 0.0;
  }
  const double r = field.region_radius.empty()
                       ? 0.0
                       : *std::max_element(field.region_radius.begin(), field.region_radius.end());
  Eigen::VectorXd sum = Eigen::VectorXd::Zero(m);
  for (double scale : o.scales_over_r) {
    const Operator op = centre_surround(mesh.V, unknowns, column_of, scale * r, o);
    sum += landweber(op, target, o.iterations);
  }
  Eigen::VectorXd out = Eigen::VectorXd::Zero(n);
  for (Eigen::Index i = 0; i < m; ++i) out[unknowns[static_cast<std::size_t>(i)]] = sum[i];
  return out;
}

}  // namespace persuade::filter
