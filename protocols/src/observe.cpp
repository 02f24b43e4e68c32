// Virtual observers on arbitrary images and their comparison with human
// fixations (observe.hpp).
#include "persuade/protocols/observe.hpp"

#include <algorithm>
#include <atomic>
#include <exception>
#include <functional>
#include <thread>
#include <cmath>
#include <fstream>
#include <limits>
#include <optional>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <ostream>
#include <set>
#include <sstream>
#include <tuple>

#include "observer_maps.hpp"
#include "persuade/core/error.hpp"
#include "persuade/core/text.hpp"
#include "persuade/protocols/viewing.hpp"

namespace persuade::protocols {
namespace fs = std::filesystem;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

InputError file_error(const fs::path& file, const std::string& message,
                      std::optional<std::int64_t> line = {},
                      std::optional<std::int64_t> column = {}) {
  return InputError(SourceLocation{file.string(), line, column}, message);
}

// The image as drawn: scaled to the placement's rectangle (whole pixels).
cv::Mat as_placed(const cv::Mat& pixels, const analysis::StimulusPlacement& placement) {
  return as_drawn(pixels,
                  cv::Size(std::max(1, static_cast<int>(std::lround(placement.drawn.width_px))),
                           std::max(1, static_cast<int>(std::lround(placement.drawn.height_px)))));
}

}  // namespace

std::vector<double> mean_priority(const AttentionMaps& maps,
                                  const std::vector<ObserverParams>& population,
                                  const DisplayGeometry& display, ScreenPoint top_left) {
  std::vector<double> mean(maps.spectral.size(), 0.0);
  for (const auto& params : population) {
    const auto one = selection_map(maps, params, display, top_left);
    for (std::size_t c = 0; c < mean.size(); ++c) mean[c] += one[c];
  }
  const double peak = mean.empty() ? 0.0 : *std::max_element(mean.begin(), mean.end());
  if (peak > 0) {
    for (double& v : mean) v /= peak;
  }
  return mean;
}

std::vector<ObserverParams> ObserveOptions::observers_params() const {
  return population.empty() ? observer_population(observers, seed) : population;
}

namespace {

ObservedImage load_image(const fs::path& file, const DisplayGeometry& display) {
  const cv::Mat pixels = cv::imread(file.string(), cv::IMREAD_COLOR);
  if (pixels.empty()) throw file_error(file, "cannot read image");
  ObservedImage image;
  image.file = file;
  image.name = file.filename().string();
  image.width = pixels.cols;
  image.height = pixels.rows;
  image.placement = analysis::StimulusPlacement::fit(display, pixels.cols, pixels.rows);
  image.maps = std::make_shared<const AttentionMaps>(
      attention_maps_of_pixels(as_placed(pixels, image.placement)));
  return image;
}

// One observer's fixations on one image, in image pixels from the onset.
void record_viewing(const ObservedImage& image, int observer, const Viewing& viewing,
                    std::vector<ImageFixation>& out) {
  const auto& drawn = image.placement.drawn;
  const double sx = image.width / drawn.width_px, sy = image.height / drawn.height_px;
  for (const Fixation& f : viewing.fixations) {
    const TimeUs start = std::max(f.onset_us, viewing.interval.onset_us);
    const TimeUs end = std::min(f.offset_us, viewing.interval.offset_us);
    if (end <= start) continue;
    const double x = (f.x_px - drawn.x_px) * sx, y = (f.y_px - drawn.y_px) * sy;
    if (!(x >= 0 && y >= 0 && x < image.width && y < image.height)) continue;  // off the image
    out.push_back({image.name, observer, x, y,
                   static_cast<double>(start - viewing.interval.onset_us) / 1e6,
                   static_cast<double>(end - start) / 1e6});
  }
}

// Runs work(i) for i in [0, n) on every core; the calling thread reports
// progress. An exception of the lowest index is rethrown, so the error a
// user sees does not depend on timing.
void parallel_indices(std::size_t n, const std::function<void(std::size_t)>& work,
                      Progress& progress) {
  const unsigned threads = std::max(1u, std::min<unsigned>(std::thread::hardware_concurrency(), 8u));
  std::atomic<std::size_t> next{0}, done{0};
  std::vector<std::exception_ptr> errors(n);
  const auto worker = [&](bool reports) {
    for (std::size_t i; (i = next.fetch_add(1)) < n;) {
      try {
        work(i);
      } catch (...) {
        errors[i] = std::current_exception();
      }
      const std::size_t finished = done.fetch_add(1) + 1;
      if (reports) progress.advance(static_cast<std::int64_t>(finished));
    }
  };
  std::vector<std::thread> pool;
  for (unsigned t = 1; t < threads; ++t) pool.emplace_back(worker, false);
  worker(true);
  for (auto& t : pool) t.join();
  progress.advance(static_cast<std::int64_t>(done.load()));
  for (auto& e : errors)
    if (e) std::rethrow_exception(e);
}

std::uint64_t viewing_seed(std::uint64_t subject_seed, std::size_t image_index) {
  return subject_seed ^ (0x9E3779B97F4A7C15ULL * (static_cast<std::uint64_t>(image_index) + 1));
}

}  // namespace

namespace {

void validate(const ObserveOptions& options) {
  if (options.observers < 1) throw InputError("--observers: at least 1 observer is needed");
  if (!(options.viewing_ms > 0)) throw InputError("--viewing-ms must be > 0");
  if (!(options.rate_hz >= 10)) throw InputError("--rate must be at least 10 Hz");
}

}  // namespace

std::vector<ObservedImage> load_images(const std::vector<fs::path>& files,
                                       const ObserveOptions& options) {
  validate(options);
  NullProgress silent;
  Progress& progress = options.progress ? *options.progress : silent;
  std::set<std::string> names, stems;
  for (const auto& file : files) {
    if (!names.insert(file.filename().string()).second ||
        !stems.insert(file.stem().string()).second)
      throw file_error(file, "another image has the same file name or stem (maps are STEM.png)");
  }
  const auto population = options.observers_params();
  std::vector<ObservedImage> images(files.size());
  progress.stage("reading images", static_cast<std::int64_t>(files.size()));
  parallel_indices(
      files.size(),
      [&](std::size_t i) {
        images[i] = load_image(files[i], options.display);
        images[i].priority =
            mean_priority(*images[i].maps, population, options.display,
                          {images[i].placement.drawn.x_px, images[i].placement.drawn.y_px});
      },
      progress);
  return images;
}

std::vector<ImageFixation> simulate_observers(const std::vector<ObservedImage>& images,
                                              const ObserveOptions& options) {
  validate(options);
  NullProgress silent;
  Progress& progress = options.progress ? *options.progress : silent;
  const auto population = options.observers_params();
  std::vector<std::vector<ImageFixation>> per_image(images.size());
  progress.stage("observing", static_cast<std::int64_t>(images.size()));
  parallel_indices(
      images.size(),
      [&](std::size_t i) {
        for (std::size_t j = 0; j < population.size(); ++j) {
          ObserverParams params = population[j];
          params.seed = viewing_seed(params.seed, i);
          params.calibration_drift_deg_per_min = 0;  // a perfect calibration, as in predict
          VirtualObserver observer(params, options.display);
          const Viewing viewing =
              simulate_viewing(observer, *images[i].maps, images[i].placement, options.display,
                               {0, options.viewing_ms, options.rate_hz});
          record_viewing(images[i], static_cast<int>(j) + 1, viewing, per_image[i]);
        }
      },
      progress);
  std::vector<ImageFixation> fixations;
  for (auto& list : per_image) fixations.insert(fixations.end(), list.begin(), list.end());
  return fixations;
}

std::map<std::string, std::pair<int, int>> image_sizes(const std::vector<ObservedImage>& images) {
  std::map<std::string, std::pair<int, int>> out;
  for (const auto& image : images) out[image.name] = {image.width, image.height};
  return out;
}

ImageMap resize_map(const ImageMap& map, int width, int height) {
  if (map.width == width && map.height == height) return map;
  cv::Mat in(map.height, map.width, CV_64F, const_cast<double*>(map.values.data()));
  cv::Mat out;
  cv::resize(in, out, cv::Size(width, height), 0, 0,
             width < map.width ? cv::INTER_AREA : cv::INTER_LINEAR);
  ImageMap r{width, height, {}};
  r.values.assign(out.ptr<double>(0), out.ptr<double>(0) + out.total());
  return r;
}

ImageMap priority_map_at(const ObservedImage& image, int width, int height) {
  return grid_map_at(image, image.priority, width, height);
}

ImageMap grid_map_at(const ObservedImage& image, const std::vector<double>& values, int width,
                     int height) {
  const AttentionMaps& maps = *image.maps;
  cv::Mat grid(maps.grid_height, maps.grid_width, CV_64F);
  for (int y = 0; y < maps.grid_height; ++y)
    for (int x = 0; x < maps.grid_width; ++x)
      grid.at<double>(y, x) = values[static_cast<std::size_t>(y) * maps.grid_width + x];
  // Cell centres sit at (i + 0.5) cells of the drawn image; resize to the
  // grid's full extent, keep the drawn part, then resize to the target.
  const int cell = static_cast<int>(std::lround(maps.cell_px));
  cv::Mat full;
  cv::resize(grid, full, cv::Size(maps.grid_width * cell, maps.grid_height * cell), 0, 0,
             cv::INTER_LINEAR);
  const cv::Mat drawn = full(cv::Rect(0, 0, maps.image_width, maps.image_height));
  cv::Mat out;
  cv::resize(drawn, out, cv::Size(width, height), 0, 0,
             width < drawn.cols ? cv::INTER_AREA : cv::INTER_LINEAR);
  ImageMap map{width, height, {}};
  map.values.reserve(static_cast<std::size_t>(width) * static_cast<std::size_t>(height));
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) map.values.push_back(std::max(0.0, out.at<double>(y, x)));
  return map;
}

void write_priority_png(const ImageMap& map, const fs::path& file) {
  const double peak =
      map.values.empty() ? 0.0 : *std::max_element(map.values.begin(), map.values.end());
  cv::Mat out(map.height, map.width, CV_16U);
  for (int y = 0; y < map.height; ++y)
    for (int x = 0; x < map.width; ++x)
      out.at<std::uint16_t>(y, x) = static_cast<std::uint16_t>(
          peak > 0 ? std::lround(65535.0 * map.at(x, y) / peak) : 0);
  bool ok = false;
  try {
    ok = cv::imwrite(file.string(), out);
  } catch (const cv::Exception&) {
    ok = false;
  }
  if (!ok) throw RunError(SourceLocation{file.string(), {}, {}}, "cannot write the map");
}

ImageMap read_map_image(const fs::path& file) {
  const cv::Mat m = cv::imread(file.string(), cv::IMREAD_ANYDEPTH | cv::IMREAD_GRAYSCALE);
  if (m.empty()) throw file_error(file, "cannot read image");
  cv::Mat d;
  m.convertTo(d, CV_64F);
  ImageMap map{d.cols, d.rows, {}};
  map.values.reserve(d.total());
  for (int y = 0; y < d.rows; ++y)
    for (int x = 0; x < d.cols; ++x) map.values.push_back(d.at<double>(y, x));
  return map;
}

namespace {

struct TableColumns {
  std::size_t image = 0, viewer = 0, x = 0, y = 0, onset = 0, duration = 0, count = 0;
};

TableColumns table_columns(const fs::path& file, std::string_view header) {
  const auto cells = text::split(header, '\t');
  const auto find = [&](std::initializer_list<std::string_view> names) -> std::size_t {
    for (std::size_t i = 0; i < cells.size(); ++i)
      for (auto n : names)
        if (text::trim(cells[i]) == n) return i;
    throw file_error(file, "missing column '" + std::string(*names.begin()) + "'", 1);
  };
  TableColumns c;
  c.image = find({"image"});
  c.viewer = find({"subject", "observer"});
  c.x = find({"x_px"});
  c.y = find({"y_px"});
  c.onset = find({"onset_s"});
  c.duration = find({"duration_s"});
  c.count = cells.size();
  return c;
}

}  // namespace

std::vector<ImageFixation> read_fixation_table(
    const fs::path& file, const std::map<std::string, std::pair<int, int>>& sizes,
    const std::string& what_images, bool match_by_stem) {
  std::ifstream in(file);
  if (!in) throw file_error(file, "cannot open");
  std::string line;
  if (!std::getline(in, line)) throw file_error(file, "empty file");
  const TableColumns columns = table_columns(file, line);
  std::vector<ImageFixation> out;
  const std::vector<std::pair<std::size_t, std::string>> numbers = {
      {columns.x, "x_px"}, {columns.y, "y_px"}, {columns.onset, "onset_s"},
      {columns.duration, "duration_s"}, {columns.viewer, "subject"}};
  for (std::int64_t n = 2; std::getline(in, line); ++n) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (text::trim(line).empty()) continue;
    const auto cells = text::split(line, '\t');
    if (cells.size() < columns.count)
      throw file_error(file, "line has " + std::to_string(cells.size()) + " cells, the header " +
                                 std::to_string(columns.count), n);
    double v[5];
    for (std::size_t k = 0; k < numbers.size(); ++k) {
      const auto value = text::parse_double(text::trim(cells[numbers[k].first]));
      if (!value || !std::isfinite(*value))
        throw file_error(file, "column '" + numbers[k].second + "': expected a number, got '" +
                                   std::string(cells[numbers[k].first]) + "'",
                         n, static_cast<std::int64_t>(numbers[k].first + 1));
      v[k] = *value;
    }
    ImageFixation f{std::string(text::trim(cells[columns.image])), static_cast<int>(v[4]),
                    v[0], v[1], v[2], v[3]};
    const auto size = sizes.find(match_by_stem ? fs::path(f.image).stem().string() : f.image);
    if (size == sizes.end())
      throw file_error(file, "image '" + f.image + "' is not among " + what_images, n);
    const auto [w, h] = size->second;
    if (!(f.x_px >= 0 && f.y_px >= 0 && f.x_px < w && f.y_px < h)) {
      std::ostringstream msg;
      msg << "point (" << cells[columns.x] << ", " << cells[columns.y] << ") is outside the image '"
          << f.image << "' (" << w << "x" << h << ")";
      throw file_error(file, msg.str(), n);
    }
    if (f.duration_s < 0) throw file_error(file, "duration_s must be >= 0", n);
    out.push_back(std::move(f));
  }
  if (out.empty()) throw file_error(file, "no fixations (only a header)");
  return out;
}

void write_fixation_table(const std::vector<ImageFixation>& fixations, std::ostream& out) {
  out << "image\tobserver\tx_px\ty_px\tonset_s\tduration_s\n";
  char buf[160];
  for (const auto& f : fixations) {
    std::snprintf(buf, sizeof buf, "%s\t%d\t%.3f\t%.3f\t%.4f\t%.4f\n", f.image.c_str(), f.viewer,
                  f.x_px, f.y_px, f.onset_s, f.duration_s);
    out << buf;
  }
}

EvaluationReport evaluate_maps(const MapAt& map_at,
                               const std::map<std::string, std::pair<int, int>>& sizes,
                               const std::vector<ImageFixation>& humans,
                               const DisplayGeometry& display, double density_sigma_deg,
                               int max_side_px, Progress* progress_sink) {
  NullProgress silent;
  Progress& progress = progress_sink ? *progress_sink : silent;
  // Relative positions of every image's fixations (the shuffled-AUC pool).
  std::map<std::string, std::vector<ImagePoint>> relative;
  for (const auto& f : humans) {
    const auto [w, h] = sizes.at(f.image);
    relative[f.image].push_back({f.x_px / w, f.y_px / h});
  }
  EvaluationReport report;
  report.density_sigma_deg = density_sigma_deg;
  progress.stage("evaluating", static_cast<std::int64_t>(relative.size()));
  AttentionScores total;
  for (const auto& [name, own] : relative) {
    const auto [w, h] = sizes.at(name);
    const double s = std::min(1.0, static_cast<double>(max_side_px) / std::max(w, h));
    const int ew = std::max(1, static_cast<int>(std::lround(w * s)));
    const int eh = std::max(1, static_cast<int>(std::lround(h * s)));
    std::vector<ImagePoint> fix, negatives;
    for (const auto& p : own) fix.push_back({p.x * ew, p.y * eh});
    for (const auto& [other, points] : relative)
      if (other != name)
        for (const auto& p : points) negatives.push_back({p.x * ew, p.y * eh});
    const auto placement = analysis::StimulusPlacement::fit(display, w, h);
    const double sigma_px =
        density_sigma_deg * display.pixels_per_degree_at_centre() * ew / placement.drawn.width_px;
    ImageEvaluation e{name, own.size(), score_map(map_at(name, ew, eh), fix, negatives, sigma_px)};
    total.nss += e.scores.nss;
    total.auc_judd += e.scores.auc_judd;
    total.auc_shuffled += e.scores.auc_shuffled;
    total.cc += e.scores.cc;
    total.kl += e.scores.kl;
    total.sim += e.scores.sim;
    report.images.push_back(std::move(e));
    progress.advance(static_cast<std::int64_t>(report.images.size()));
  }
  const double n = static_cast<double>(report.images.size());
  report.mean = {total.nss / n, total.auc_judd / n, total.auc_shuffled / n,
                 total.cc / n,  total.kl / n,       total.sim / n};
  return report;
}

ScanpathStatistics scanpath_statistics(const std::vector<ImageFixation>& fixations,
                                       const std::map<std::string, std::pair<int, int>>& sizes,
                                       const DisplayGeometry& display, double viewing_ms) {
  std::map<std::pair<std::string, int>, std::vector<const ImageFixation*>> viewings;
  for (const auto& f : fixations) viewings[{f.image, f.viewer}].push_back(&f);
  ScanpathStatistics s;
  std::size_t counted = 0;
  for (auto& [key, list] : viewings) {
    std::stable_sort(list.begin(), list.end(),
                     [](const auto* a, const auto* b) { return a->onset_s < b->onset_s; });
    const auto [w, h] = sizes.at(key.first);
    const auto placement = analysis::StimulusPlacement::fit(display, w, h);
    const auto& d = placement.drawn;
    for (std::size_t i = 0; i < list.size(); ++i) {
      s.durations.push_back(list[i]->duration_s * 1000);
      if (list[i]->onset_s * 1000 < viewing_ms) ++counted;
      if (i == 0) continue;
      s.amplitudes.push_back(display.angle_between_deg(
          d.x_px + list[i - 1]->x_px * d.width_px / w, d.y_px + list[i - 1]->y_px * d.height_px / h,
          d.x_px + list[i]->x_px * d.width_px / w, d.y_px + list[i]->y_px * d.height_px / h));
    }
  }
  s.duration_ms = summarise_distribution(s.durations);
  s.amplitude_deg = summarise_distribution(s.amplitudes);
  s.fixations_per_s = viewings.empty() ? kNaN
                                        : static_cast<double>(counted) /
                                              (static_cast<double>(viewings.size()) * viewing_ms / 1000);
  return s;
}

}  // namespace persuade::protocols
