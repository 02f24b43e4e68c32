// Fixation detection + ROI metrics in memory, one core.
// Target (docs/fixations.md): >= 50 M samples/s for paper detection plus
// per-trial ROI metrics. Baseline in the same run: the textbook loop that
// calls DisplayGeometry::angle_between_deg per sample.
#include <benchmark/benchmark.h>
#include <malloc.h>
#include <sched.h>

#include <cstdio>
#include <string>

#include "persuade/analysis/fixations.hpp"
#include "persuade/analysis/gaze_io.hpp"
#include "persuade/analysis/trial_metrics.hpp"
#include "synthetic_gaze.hpp"

namespace pa = persuade::analysis;
using persuade::DisplayGeometry;
using persuade::GazeTrace;

namespace {

constexpr std::size_t kSamples = 10'000'000;

const GazeTrace& trace() {
  static const GazeTrace t = persuade::bench::synthetic_gaze(kSamples);
  return t;
}

const DisplayGeometry kDisplay = DisplayGeometry::paper_default();

// Naive baseline: per-sample trigonometric velocity, then the same grouping.
std::size_t naive_paper(const GazeTrace& t) {
  const auto v = pa::point_to_point_velocity_deg_s(t, kDisplay);
  std::size_t fixations = 0, n = 0;
  double sx = 0, sy = 0;
  const auto close = [&] {
    if (n >= 8) ++fixations;
    n = 0;
  };
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (!t.valid[i] || v[i] > 15.0) {
      close();
      continue;
    }
    if (n > 0) {
      const double dx = t.x_px[i] - sx / n, dy = t.y_px[i] - sy / n;
      if (dx * dx + dy * dy <= 225) {
        ++n, sx += t.x_px[i], sy += t.y_px[i];
        continue;
      }
      close();
    }
    n = 1, sx = t.x_px[i], sy = t.y_px[i];
  }
  close();
  return fixations;
}

// The project TSV of the same trace, as persuade writes it.
const std::string& trace_tsv() {
  static const std::string text = [] {
    const GazeTrace& t = trace();
    std::string out = "time_us\tx_px\ty_px\tpupil\tvalid\n";
    out.reserve(t.size() * 36);
    char buf[64];
    for (std::size_t i = 0; i < t.size(); ++i) {
      const int n = std::snprintf(
          buf, sizeof buf, "%lld\t%.2f\t%.2f\t3.0\t%d\n", static_cast<long long>(t.time_us[i]),
          t.valid[i] ? t.x_px[i] : 0.0, t.valid[i] ? t.y_px[i] : 0.0, static_cast<int>(t.valid[i]));
      out.append(buf, static_cast<std::size_t>(n));
    }
    return out;
  }();
  return text;
}

// Parsing the TSV from memory (design target: >= 200 MB/s), on every CPU
// of the process's affinity mask (the reader splits large inputs into
// line-aligned chunks, one thread each) and, as the baseline, confined to
// one CPU (one thread). Reported with wall time and process CPU time.
void parse_tsv(benchmark::State& state, bool one_cpu) {
  const std::string& text = trace_tsv();
  cpu_set_t all;
  CPU_ZERO(&all);
  ::sched_getaffinity(0, sizeof all, &all);
  if (one_cpu) {
    cpu_set_t one;
    CPU_ZERO(&one);
    for (int c = 0; c < CPU_SETSIZE; ++c) {
      if (CPU_ISSET(c, &all)) {
        CPU_SET(c, &one);
        break;
      }
    }
    ::sched_setaffinity(0, sizeof one, &one);
  }
  for (auto _ : state) {
    const auto r = pa::parse_gaze_text(text, "bench.tsv");
    benchmark::DoNotOptimize(r.trace.x_px.data());
  }
  ::sched_setaffinity(0, sizeof all, &all);
  state.counters["cpus"] = one_cpu ? 1 : CPU_COUNT(&all);
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * trace().size()));
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * text.size()));
}
void BM_ParseTsvInMemory(benchmark::State& state) {
  parse_tsv(state, false);
}
void BM_ParseTsvInMemoryOneCpu(benchmark::State& state) {
  parse_tsv(state, true);
}

// Memory floor: one pass reading every array the detector reads.
void BM_ReadTraceFloor(benchmark::State& state) {
  const GazeTrace& t = trace();
  for (auto _ : state) {
    double sx = 0, sy = 0;
    std::int64_t st = 0, sv = 0;
    for (std::size_t i = 0; i < t.size(); ++i) {
      sx += t.x_px[i];
      sy += t.y_px[i];
      st += t.time_us[i];
      sv += t.valid[i];
    }
    benchmark::DoNotOptimize(sx + sy + static_cast<double>(st + sv));
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * t.size()));
}

void BM_NaiveTrigBaseline(benchmark::State& state) {
  trace();  // generated outside the timed loop
  for (auto _ : state) benchmark::DoNotOptimize(naive_paper(trace()));
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * trace().size()));
}

void detect(benchmark::State& state, pa::DetectorKind kind, bool labels) {
  pa::FixationParams p;
  p.detector = kind;
  pa::SampleLabels l;
  std::size_t count = 0;
  trace();  // generated outside the timed loop
  for (auto _ : state) {
    const auto r = pa::detect_fixations(trace(), kDisplay, p, labels ? &l : nullptr);
    count = r.fixations.size();
    benchmark::DoNotOptimize(r.fixations.data());
  }
  state.counters["fixations"] = static_cast<double>(count);
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * trace().size()));
}

void BM_DetectPaper(benchmark::State& s) {
  detect(s, pa::DetectorKind::paper, false);
}
void BM_DetectPaperWithLabels(benchmark::State& s) {
  detect(s, pa::DetectorKind::paper, true);
}
void BM_DetectIvtSmoothed(benchmark::State& s) {
  detect(s, pa::DetectorKind::ivt_smoothed, false);
}
void BM_DetectIdt(benchmark::State& s) {
  detect(s, pa::DetectorKind::idt, false);
}

// The figure: paper detection + ROI metrics for every 5 s trial.
void BM_DetectPaperPlusTrialMetrics(benchmark::State& state) {
  const GazeTrace& t = trace();
  const auto roi = pa::Roi::from_rect(400, 300, 880, 724);
  const pa::StimulusPlacement placement{};
  double sum = 0;
  for (auto _ : state) {
    const auto r = pa::detect_fixations(t, kDisplay, {});
    for (persuade::TimeUs onset = 0; onset < t.time_us.back(); onset += 5'000'000) {
      const auto m =
          pa::compute_trial_metrics(t, r.fixations, {onset, onset + 5'000'000}, roi, placement);
      sum += m.fixation_ms;
    }
    benchmark::DoNotOptimize(sum);
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * t.size()));
}

void BM_TrialMetricsOnly(benchmark::State& state) {
  const GazeTrace& t = trace();
  const auto roi = pa::Roi::from_rect(400, 300, 880, 724);
  const auto r = pa::detect_fixations(t, kDisplay, {});
  double sum = 0;
  for (auto _ : state) {
    for (persuade::TimeUs onset = 0; onset < t.time_us.back(); onset += 5'000'000) {
      sum += pa::compute_trial_metrics(t, r.fixations, {onset, onset + 5'000'000}, roi, {})
                 .fixation_ms;
    }
    benchmark::DoNotOptimize(sum);
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * t.size()));
}

}  // namespace

BENCHMARK(BM_ParseTsvInMemoryOneCpu)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();
BENCHMARK(BM_ParseTsvInMemory)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();
BENCHMARK(BM_ReadTraceFloor)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_NaiveTrigBaseline)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DetectPaper)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DetectPaperWithLabels)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DetectPaperPlusTrialMetrics)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_TrialMetricsOnly)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DetectIvtSmoothed)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DetectIdt)->Unit(benchmark::kMillisecond);
// The persuade executable sets these malloc options at start-up (app/main.cpp);
// mirror them so large buffers are reused instead of re-faulted each time.
int main(int argc, char** argv) {
  mallopt(M_MMAP_THRESHOLD, 256 * 1024 * 1024);
  mallopt(M_TRIM_THRESHOLD, 1024 * 1024 * 1024);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
