// Gaze input entry points: format names, choosing a reader, the sampling interval.
#include "persuade/analysis/gaze_io.hpp"

#include <algorithm>
#include <cstdint>
#include <vector>

#include "gaze_large_file.hpp"
#include "gaze_text.hpp"
#include "persuade/core/error.hpp"
#include "persuade/core/text.hpp"

namespace persuade::analysis {
namespace {

GazeFormat format_from_extension(const std::filesystem::path& path) {
  const std::string ext = text::to_lower(path.extension().string());
  if (ext == ".asc") return GazeFormat::asc;
  if (ext == ".csv") return GazeFormat::csv;
  return GazeFormat::tsv;
}

}  // namespace

GazeFormat parse_gaze_format(std::string_view name) {
  if (name == "auto") return GazeFormat::automatic;
  if (name == "tsv") return GazeFormat::tsv;
  if (name == "csv") return GazeFormat::csv;
  if (name == "asc") return GazeFormat::asc;
  throw InputError("unknown gaze format '" + std::string(name) +
                   "' (choose auto, tsv, csv or asc)");
}

std::string_view to_string(GazeFormat format) {
  switch (format) {
    case GazeFormat::automatic:
      return "auto";
    case GazeFormat::tsv:
      return "tsv";
    case GazeFormat::csv:
      return "csv";
    case GazeFormat::asc:
      return "asc";
  }
  return "auto";
}

GazeRecording parse_gaze_text(std::string_view text, std::string_view file_name,
                              const GazeReadOptions& options) {
  if (options.format == GazeFormat::asc) return detail::parse_asc(text, file_name, options);
  return detail::parse_delimited(text, file_name, options);
}

GazeRecording read_gaze_file(const std::filesystem::path& path, const GazeReadOptions& options) {
  const detail::MappedFile file(path);
  GazeReadOptions resolved = options;
  if (resolved.format == GazeFormat::automatic) resolved.format = format_from_extension(path);
  if (file.text().empty()) throw InputError(SourceLocation{path.string(), {}, {}}, "empty file");
  return parse_gaze_text(file.text(), path.string(), resolved);
}

double estimate_sample_interval_us(const GazeTrace& trace, std::string_view file_name) {
  if (trace.size() < 2) {
    throw InputError(SourceLocation{std::string(file_name), {}, {}},
                     "need at least two samples to measure the sampling interval, got " +
                         std::to_string(trace.size()));
  }
  // Exact median without sorting 10^7 values: a counting histogram of the
  // (integer microsecond) differences below 65.536 ms - every tracker above
  // 15.3 Hz - plus a sorted list of the rare larger ones (pauses, drops).
  constexpr std::size_t kBins = 1u << 16;
  std::vector<std::uint32_t> counts(kBins, 0);
  std::vector<TimeUs> large;
  std::int64_t positive = 0;
  for (std::size_t i = 1; i < trace.size(); ++i) {
    const TimeUs d = trace.time_us[i] - trace.time_us[i - 1];
    if (d <= 0) continue;
    ++positive;
    if (static_cast<std::uint64_t>(d) < kBins) {
      ++counts[static_cast<std::size_t>(d)];
    } else {
      large.push_back(d);
    }
  }
  if (positive == 0) {
    throw InputError(SourceLocation{std::string(file_name), {}, {}},
                     "all timestamps are equal; cannot measure the sampling interval");
  }
  std::sort(large.begin(), large.end());
  // Lower median: the element of rank (positive - 1) / 2.
  const std::int64_t rank = (positive - 1) / 2;
  double median = 0;
  std::int64_t seen = 0;
  bool found = false;
  for (std::size_t d = 0; d < kBins && !found; ++d) {
    seen += counts[d];
    if (seen > rank) {
      median = static_cast<double>(d);
      found = true;
    }
  }
  if (!found) median = static_cast<double>(large[static_cast<std::size_t>(rank - seen)]);
  // The median is robust to dropped samples and pauses; the mean of the
  // differences near it then recovers a fractional period from jittered
  // integer timestamps (60 Hz in whole ms: 16, 17, 17 -> 16.667 ms).
  double sum = 0;
  std::int64_t count = 0;
  const auto take = [&](double d, std::int64_t times) {
    if (d >= 0.5 * median && d <= 1.5 * median) {
      sum += d * static_cast<double>(times);
      count += times;
    }
  };
  for (std::size_t d = 1; d < kBins; ++d) {
    if (counts[d] != 0) take(static_cast<double>(d), counts[d]);
  }
  for (const TimeUs d : large) take(static_cast<double>(d), 1);
  return sum / static_cast<double>(count);
}

}  // namespace persuade::analysis
