// Saliency (fast path vs the straightforward nanoflann baseline) and mean
// curvature on the armadillo and on a 557 K-vertex subdivided mesh.
//
//   build/bench/filter_core/filter_core_bench
//
// Counters: cpu_s = process CPU seconds (all threads) per iteration, so the
// figures mean something on a shared machine; peak_rss_MB = the process's
// peak resident set so far. Without ../shared/data the armadillo is replaced
// by the procedural creatures (30 K vertices) and the subdivided bunny by a
// 655 K-vertex golf ball.
#include <sys/resource.h>

#include <benchmark/benchmark.h>

#include <filesystem>
#include <map>
#include <string>

#include "persuade/filter/curvature.hpp"
#include "persuade/filter/mesh_io.hpp"
#include "persuade/filter/procedural.hpp"
#include "persuade/filter/saliency.hpp"
#include "persuade/filter/subdivision.hpp"

namespace {

using namespace persuade::filter;

double process_cpu_seconds() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  const auto seconds = [](const timeval& t) {
    return static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_usec);
  };
  return seconds(usage.ru_utime) + seconds(usage.ru_stime);
}

double peak_rss_mb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) / 1024.0;
}

const std::filesystem::path kMeshes = std::filesystem::path(PERSUADE_SHARED_DATA_DIR) / "meshes";

const Mesh& test_mesh(const std::string& name) {
  static std::map<std::string, Mesh> cache;
  auto it = cache.find(name);
  if (it != cache.end()) return it->second;
  Mesh mesh;
  if (name == "armadillo") {
    mesh = std::filesystem::exists(kMeshes / "armadillo.off") ? read_mesh(kMeshes / "armadillo.off")
                                                              : creatures({.min_vertices = 26000});
  } else {  // "subdivided": the bunny, Loop-subdivided twice (557 164 vertices)
    mesh = std::filesystem::exists(kMeshes / "stanford-bunny.obj")
               ? subdivide_to(read_mesh(kMeshes / "stanford-bunny.obj"), 557000)
               : golf_ball({.min_vertices = 557000});
  }
  return cache.emplace(name, std::move(mesh)).first->second;
}

/// Every `stride`-th vertex (all when stride is 1).
std::vector<int> every(const Mesh& mesh, int stride) {
  std::vector<int> subset;
  for (int v = 0; v < mesh.vertex_count(); v += stride) subset.push_back(v);
  return subset;
}

template <class Work>
void timed(benchmark::State& state, const Mesh& mesh, Work work, std::int64_t vertices) {
  double cpu = 0;
  for (auto _ : state) {
    const double before = process_cpu_seconds();
    work();
    cpu += process_cpu_seconds() - before;
  }
  const auto iterations = static_cast<double>(state.iterations());
  state.counters["cpu_s"] = cpu / iterations;
  state.counters["vertices"] = static_cast<double>(vertices);
  state.counters["mesh_vertices"] = static_cast<double>(mesh.vertex_count());
  state.counters["cpu_us_per_vertex"] = 1e6 * cpu / iterations / static_cast<double>(vertices);
  state.counters["peak_rss_MB"] = peak_rss_mb();
}

void SaliencyFast(benchmark::State& state, const char* name, int stride) {
  const Mesh& mesh = test_mesh(name);
  const std::vector<int> subset = every(mesh, stride);
  timed(
      state, mesh,
      [&] {
        if (stride == 1)
          benchmark::DoNotOptimize(mesh_saliency(mesh).saliency.data());
        else
          benchmark::DoNotOptimize(mesh_saliency_subset(mesh, subset).saliency.data());
      },
      static_cast<std::int64_t>(subset.size()));
}

void SaliencyReference(benchmark::State& state, const char* name, int stride) {
  const Mesh& mesh = test_mesh(name);
  const std::vector<int> subset = every(mesh, stride);
  timed(
      state, mesh,
      [&] {
        benchmark::DoNotOptimize(
            mesh_saliency_reference(
                mesh, {}, stride == 1 ? std::span<const int>{} : std::span<const int>(subset))
                .saliency.data());
      },
      static_cast<std::int64_t>(subset.size()));
}

void MeanCurvature(benchmark::State& state, const char* name) {
  const Mesh& mesh = test_mesh(name);
  timed(
      state, mesh, [&] { benchmark::DoNotOptimize(mean_curvature(mesh).data()); },
      mesh.vertex_count());
}

}  // namespace

BENCHMARK_CAPTURE(SaliencyFast, armadillo, "armadillo", 1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(SaliencyReference, armadillo, "armadillo", 1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(1);
// The 557 K mesh: the baseline would take hours on every vertex, so both
// implementations run on every 256th vertex (same neighbourhoods, same
// per-vertex cost) and the fast path also once on the whole mesh.
BENCHMARK_CAPTURE(SaliencyFast, subdivided_every_256th, "subdivided", 256)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(1);
BENCHMARK_CAPTURE(SaliencyReference, subdivided_every_256th, "subdivided", 256)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(1);
BENCHMARK_CAPTURE(MeanCurvature, armadillo, "armadillo")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(MeanCurvature, subdivided, "subdivided")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(SaliencyFast, subdivided_all, "subdivided", 1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(1);

BENCHMARK_MAIN();
