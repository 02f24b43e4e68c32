// persuade fixations: gaze file -> FIXATIONS.tsv (+ per-sample labels).
#include <iostream>
#include <memory>

#include "cli_support.hpp"
#include "commands.hpp"
#include "persuade/analysis/fixations.hpp"
#include "persuade/analysis/gaze_io.hpp"
#include "persuade/core/atomic_output.hpp"
#include "persuade/core/display.hpp"
#include "persuade/core/error.hpp"

namespace persuade::app {
namespace {

struct FixationsOptions {
  std::string gaze;
  std::string output;
  std::string labels_output;
  std::string display = DisplayGeometry::paper_default().to_string();
  std::string detector = "paper";
  std::string format = "auto";
  std::string columns;
  std::string eye = "auto";
  analysis::FixationParams params;
  bool json = false;
};

void run_fixations(const FixationsOptions& o) {
  // Parse everything before touching the outputs, so bad input leaves none.
  analysis::FixationParams params = o.params;
  params.detector = analysis::parse_detector(o.detector);
  params.validate();
  const DisplayGeometry display = DisplayGeometry::parse(o.display);
  analysis::GazeReadOptions read;
  read.format = analysis::parse_gaze_format(o.format);
  read.eye = analysis::parse_asc_eye(o.eye);
  if (!o.columns.empty()) read.columns = analysis::ColumnMapping::parse(o.columns);

  auto progress = make_terminal_progress(o.json);
  progress->stage("reading " + o.gaze, 0);
  const analysis::GazeRecording recording = analysis::read_gaze_file(o.gaze, read);
  progress->stage("detecting fixations", 0);
  analysis::SampleLabels labels;
  const bool want_labels = !o.labels_output.empty();
  analysis::FixationResult result = [&] {
    try {
      return analysis::detect_fixations(recording.trace, display, params,
                                        want_labels ? &labels : nullptr);
    } catch (const InputError& e) {
      // Name the file for errors about its contents (e.g. too few samples).
      if (!e.location().file.empty()) throw;
      throw InputError(SourceLocation{o.gaze, {}, {}}, e.message());
    }
  }();

  progress->stage("writing " + o.output, 0);
  AtomicOutput fixations_out(o.output);
  std::unique_ptr<AtomicOutput> labels_out;
  if (want_labels) labels_out = std::make_unique<AtomicOutput>(o.labels_output);
  analysis::write_fixations_tsv(fixations_out.stream(), result.fixations, display);
  if (labels_out) analysis::write_labels_tsv(labels_out->stream(), recording.trace, labels);
  fixations_out.commit();
  if (labels_out) labels_out->commit();

  std::int64_t valid = 0;
  for (auto v : recording.trace.valid) valid += v;
  double fixation_ms = 0;
  for (const auto& f : result.fixations) fixation_ms += f.duration_ms;
  if (o.json) {
    nlohmann::json j{
        {"input", o.gaze},
        {"format", std::string(analysis::to_string(recording.format))},
        {"samples", recording.trace.size()},
        {"valid_samples", valid},
        {"messages", recording.messages.size()},
        {"sample_interval_ms", result.sample_interval_us * 1e-3},
        {"detector", std::string(analysis::to_string(params.detector))},
        {"velocity_deg_s", params.velocity_threshold_deg_s},
        {"merge_px", params.merge_px},
        {"min_ms", params.min_duration_ms},
        {"display", display.to_string()},
        {"fixations", result.fixations.size()},
        {"fixation_ms", fixation_ms},
        {"output", o.output},
    };
    if (!recording.eye.empty()) j["eye"] = recording.eye;
    if (want_labels) j["labels_output"] = o.labels_output;
    print_json(j);
  } else {
    std::cout << result.fixations.size() << " fixations from " << recording.trace.size()
              << " samples (" << valid << " valid, interval " << result.sample_interval_us * 1e-3
              << " ms) -> " << o.output << '\n';
  }
}

}  // namespace

void register_fixations_commands(CLI::App& root) {
  auto options = std::make_shared<FixationsOptions>();
  auto* cmd = root.add_subcommand(
      "fixations",
      "Detect fixations in a gaze recording (paper section 6.2) and write FIXATIONS.tsv");
  cmd->add_option("GAZE", options->gaze,
                  "Gaze file: project TSV (time_ms|time_us, x_px, y_px[, pupil, valid]), "
                  "CSV/TSV with --columns, or EyeLink .asc")
      ->required();
  cmd->add_option("-o,--output", options->output, "FIXATIONS.tsv to write")->required();
  cmd->add_option("--labels-out", options->labels_output,
                  "Also write one line per sample: sample, time_ms, class "
                  "(fixation|saccade|lost), fixation_id");
  cmd->add_option("--display", options->display,
                  "Display geometry WxHpx,WxHmm,Dmm (default: the paper's 17-inch 1280x1024 "
                  "at 24 in)")
      ->capture_default_str();
  cmd->add_option("--detector", options->detector,
                  "paper (I-VT + 15 px running-centroid merge, default), ivt-smoothed "
                  "(Savitzky-Golay velocity, for high rates), idt (dispersion threshold)")
      ->capture_default_str();
  cmd->add_option("--velocity", options->params.velocity_threshold_deg_s,
                  "Saccade velocity threshold in deg/s (paper, ivt-smoothed)")
      ->capture_default_str();
  cmd->add_option("--merge-px", options->params.merge_px,
                  "Merge radius in screen px around the running fixation centroid")
      ->capture_default_str();
  cmd->add_option("--min-ms", options->params.min_duration_ms,
                  "Minimum fixation duration in ms (duration = samples x interval)")
      ->capture_default_str();
  cmd->add_option("--max-gap-factor", options->params.max_gap_factor,
                  "A timestamp gap above this many sampling intervals ends a fixation")
      ->capture_default_str();
  cmd->add_option("--smooth-ms", options->params.smoothing_window_ms,
                  "ivt-smoothed: Savitzky-Golay window in ms (at least 3 samples)")
      ->capture_default_str();
  cmd->add_option("--dispersion-deg", options->params.dispersion_deg,
                  "idt: dispersion threshold (max-min)x + (max-min)y in degrees")
      ->capture_default_str();
  cmd->add_flag(
      "--first-sample-merge",
      [options](std::int64_t) {
        options->params.merge_reference = analysis::MergeReference::first_sample;
      },
      "Measure the merge radius from a fixation's first sample instead of its running centroid");
  cmd->add_option("--format", options->format, "auto (by extension), tsv, csv or asc")
      ->capture_default_str();
  cmd->add_option("--columns", options->columns,
                  "Column mapping for other trackers' CSV/TSV: "
                  "time=NAME[:s|ms|us],x=NAME,y=NAME[,pupil=NAME][,valid=NAME]");
  cmd->add_option("--eye", options->eye,
                  "EyeLink binocular files: auto (left), left, right, average")
      ->capture_default_str();
  cmd->add_flag("--json", options->json, "Print a one-object JSON summary on stdout");
  cmd->callback([options] { run_fixations(*options); });
}

}  // namespace persuade::app
