// Persuasion filter at the paper's largest size: 650 K vertices involved,
// 5 iterations (paper: 15 s on a 2.93 GHz Core 2; target here ≤ 1 s on 2
// cores). Baseline in the same run: the straightforward bilateral
// displacement (fresh grid and per-vertex radius search, double, std::exp,
// one thread) for one iteration over the same vertices; the fast path must
// agree with it to 1e-6 (checked here on every vertex, reported as a counter).
//
//   ./build/bench/filter_persuasion/bench_filter_persuasion
#include <sys/resource.h>

#include <cmath>
#include <memory>

#include <benchmark/benchmark.h>

#include "persuade/filter/bilateral.hpp"
#include "persuade/filter/normals.hpp"
#include "persuade/filter/persuasion.hpp"
#include "persuade/filter/procedural.hpp"

namespace {

using namespace persuade;
using namespace persuade::filter;

// A level-8 icosphere (655,362 vertices) with radial ripples, and a cap
// region whose 3r band covers all but a small cap at the far pole.
struct Scene {
  Mesh mesh;
  DistanceField field;
  Scene() {
    mesh = icosphere(8);
    for (Eigen::Index v = 0; v < mesh.V.rows(); ++v) {
      const Eigen::RowVector3d p = mesh.V.row(v);
      mesh.V.row(v) =
          p * (1.0 + 0.01 * std::sin(17 * p.x()) * std::sin(13 * p.y()) * std::sin(11 * p.z()));
    }
    const RoiSelection s = select_roi(mesh, RoiSpec::parse("sphere:0,0,1,0.96"));
    field = compute_distance_field(mesh, {s});
  }
};

const Scene& scene() {
  static const Scene s;
  return s;
}

double peak_rss_mb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) / 1024.0;
}

void BM_PersuasionFilter650K(benchmark::State& state) {
  const Scene& s = scene();
  std::int64_t involved = 0, candidates = 0;
  for (auto _ : state) {
    PersuasionFilter filter(s.mesh, s.field, {});
    Vertices out = filter.run();
    benchmark::DoNotOptimize(out.data());
    involved = static_cast<std::int64_t>(filter.involved().size());
  }
  {
    std::vector<int> set = s.field.involved_vertices();
    candidates = BilateralDisplacementSolver(s.mesh.V, set).candidate_count();
  }
  state.counters["vertices"] = static_cast<double>(s.mesh.V.rows());
  state.counters["involved"] = static_cast<double>(involved);
  state.counters["candidates"] = static_cast<double>(candidates);
  state.counters["peak_rss_MB"] = peak_rss_mb();
}
BENCHMARK(BM_PersuasionFilter650K)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime()
    ->Iterations(3);

// What `persuade filter --json` reports as seconds: ROI selection, distance
// field, neighbour search and the 5 iterations.
void BM_PersuadeMeshPipeline650K(benchmark::State& state) {
  const Scene& s = scene();
  for (auto _ : state) {
    auto result = persuade_mesh(s.mesh, {RoiSpec::parse("sphere:0,0,1,0.96")}, {}, {});
    benchmark::DoNotOptimize(result.V.data());
  }
  state.counters["peak_rss_MB"] = peak_rss_mb();
}
BENCHMARK(BM_PersuadeMeshPipeline650K)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime()
    ->Iterations(2);

void BM_BilateralFastOneIteration(benchmark::State& state) {
  const Scene& s = scene();
  const std::vector<int> set = s.field.involved_vertices();
  const RowVectors3 normals = vertex_normals(s.mesh)(set, Eigen::all);
  BilateralDisplacementSolver solver(s.mesh.V, set);
  Eigen::VectorXd d;
  for (auto _ : state) {
    solver.compute(s.mesh.V, normals, d);
    benchmark::DoNotOptimize(d.data());
  }
  state.counters["involved"] = static_cast<double>(set.size());
}
BENCHMARK(BM_BilateralFastOneIteration)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();

void BM_BilateralBaselineOneIteration(benchmark::State& state) {
  const Scene& s = scene();
  const std::vector<int> set = s.field.involved_vertices();
  const RowVectors3 normals = vertex_normals(s.mesh);
  const BilateralParams params{};
  Eigen::VectorXd reference;
  for (auto _ : state) {
    reference = bilateral_displacement_reference(s.mesh.V, normals, set, params);
    benchmark::DoNotOptimize(reference.data());
  }
  BilateralDisplacementSolver solver(s.mesh.V, set, params);
  Eigen::VectorXd fast;
  solver.compute(s.mesh.V, normals(set, Eigen::all), fast);
  state.counters["max_abs_diff"] = (fast - reference).cwiseAbs().maxCoeff();
  state.counters["max_abs_d"] = reference.cwiseAbs().maxCoeff();
}
BENCHMARK(BM_BilateralBaselineOneIteration)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime()
    ->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
