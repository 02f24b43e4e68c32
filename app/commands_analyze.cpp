// `persuade analyze TRIALS.csv|STORE -o REPORT_DIR`: wiring only; the work is
// in persuade::analysis::analyze_trials (analysis/report.hpp) on a trial
// source (analysis/trial_source.hpp): the trials table, or a recording store
// (told apart by its content) read in memory.
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>

#include "cli_support.hpp"
#include "commands.hpp"
#include "filter_figures.hpp"
#include "persuade/analysis/report.hpp"
#include "persuade/analysis/trial_source.hpp"
#include "persuade/core/atomic_output.hpp"
#include "persuade/core/error.hpp"
#include "persuade/store/store_reader.hpp"

namespace persuade::app {
namespace {

struct AnalyzeArgs {
  std::string trials_csv;
  std::string output;
  std::string display;
  std::string detector = "paper";
  double velocity_deg_s = 15.0;
  double merge_px = 15.0;
  double spike_ms = 20.0;
  double min_ms = 133.0;
  double max_track_loss_percent = 25.0;
  int ss_type = 3;
  std::string measure = "roi_percent";
  double max_accuracy_deg = -1;  ///< < 0: the protocol's rule (a store), else none
  double heatmap_sigma_deg = 1.0;
  std::string gaze_format = "auto";
  std::string columns;
  std::string stimuli;
  bool json = false;
};

std::string number_text(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%g", v);
  return buffer;
}

analysis::AnalyzeOptions to_options(const AnalyzeArgs& a) {
  analysis::AnalyzeOptions o;
  if (!a.display.empty()) o.display = DisplayGeometry::parse(a.display);
  o.fixation.detector = analysis::parse_detector(a.detector);
  o.fixation.velocity_threshold_deg_s = a.velocity_deg_s;
  o.fixation.merge_px = a.merge_px;
  o.fixation.spike_max_ms = a.spike_ms;
  o.fixation.min_duration_ms = a.min_ms;
  o.metrics.max_track_loss_percent = a.max_track_loss_percent;
  o.ss_type = static_cast<analysis::SsType>(a.ss_type);
  o.measure = analysis::parse_trial_measure(a.measure);
  if (a.max_accuracy_deg >= 0) o.quality.max_mean_accuracy_deg = a.max_accuracy_deg;
  o.heatmap_sigma_deg = a.heatmap_sigma_deg;
  o.gaze.format = analysis::parse_gaze_format(a.gaze_format);
  if (!a.columns.empty()) o.gaze.columns = analysis::ColumnMapping::parse(a.columns);
  o.command_line =
      "persuade analyze " + a.trials_csv + " -o " + a.output + " --display " +
      o.display.to_string() + " --detector " + a.detector + " --velocity " +
      number_text(a.velocity_deg_s) + " --merge-px " + number_text(a.merge_px) + " --spike-ms " +
      number_text(a.spike_ms) + " --min-ms " + number_text(a.min_ms) + " --max-track-loss " +
      number_text(a.max_track_loss_percent) + " --ss-type " + std::to_string(a.ss_type) +
      " --measure " + a.measure +
      (a.max_accuracy_deg >= 0 ? " --max-accuracy-deg " + number_text(a.max_accuracy_deg)
                               : std::string()) +
      " --heatmap-sigma " + number_text(a.heatmap_sigma_deg);
  return o;
}

void run_analyze(const AnalyzeArgs& a) {
  analysis::AnalyzeOptions options = to_options(a);
  const auto progress = make_terminal_progress(a.json);
  std::unique_ptr<analysis::TrialSource> source;
  if (store::looks_like_recording_store(a.trials_csv)) {
    const std::filesystem::path store_path = a.trials_csv;
    const std::filesystem::path stimuli =
        a.stimuli.empty() ? store_path.parent_path() / "stimuli" : std::filesystem::path(a.stimuli);
    source = analysis::open_store_trials(store_path, stimuli);
    options.study_note = source->provenance();
    const auto study = store::StoreReader(store_path).study();
    if (a.display.empty()) options.display = study.display;
    if (!study.protocol_text.empty()) {
      const protocols::Protocol protocol =
          protocols::parse_protocol(study.protocol_text, store_path.string() + " (protocol)");
      if (a.max_accuracy_deg < 0)
        options.quality.max_mean_accuracy_deg = protocol.quality.max_mean_accuracy_deg;
      // Figs. 8 and 3 need the built stimuli too; without them the report
      // has neither.
      if (std::filesystem::exists(stimuli / "manifest.json"))
        options.stimulus_figures =
            stimulus_report_figures(protocol, protocols::read_manifest(stimuli));
    }
  } else {
    source = analysis::open_trials_table(a.trials_csv, options.gaze);
  }
  const analysis::AnalysisSummary summary =
      analysis::analyze_trials(*source, a.output, options, *progress);
  if (a.json) {
    nlohmann::json j = nlohmann::json::parse(read_file(summary.report_dir / "summary.json"));
    j["report_dir"] = summary.report_dir.string();
    j["files"] = summary.files;
    print_json(j);
    return;
  }
  std::cout << "Analysed " << summary.trials.size() << " trials of " << summary.subjects
            << " subjects (" << summary.excluded_trials << " excluded).\n"
            << "Report: " << (summary.report_dir / "index.html").string() << '\n';
}

}  // namespace

void register_analyze_commands(CLI::App& root) {
  auto args = std::make_shared<AnalyzeArgs>();
  auto* cmd = root.add_subcommand(
      "analyze", "The paper's Tables 1-3, Fig. 6 and Fig. 7 from a TRIALS.csv (docs/analysis.md)");
  cmd->add_option("TRIALS", args->trials_csv,
                  "TRIALS.csv (one row per subject and trial) or a recording store")
      ->required();
  cmd->add_option("--stimuli", args->stimuli,
                  "With a store: the stimulus folder (default: 'stimuli' beside the store)");
  cmd->add_option("-o,--output", args->output, "Report folder (written atomically)")->required();
  cmd->add_option("--display", args->display,
                  "Display geometry WxHpx,WxHmm,Dmm (default: the paper's "
                  "1280x1024px,337.9x270.3mm,609.6mm)");
  cmd->add_option("--detector", args->detector, "Fixation detector: paper, ivt-smoothed or idt")
      ->capture_default_str();
  cmd->add_option("--velocity", args->velocity_deg_s, "Saccade velocity threshold, deg/s")
      ->capture_default_str();
  cmd->add_option("--merge-px", args->merge_px, "Fixation merge radius, screen px")
      ->capture_default_str();
  cmd->add_option("--spike-ms", args->spike_ms,
                  "Noise excursions this short that return within the merge radius do not "
                  "split a fixation (0 = the paper's rule)")
      ->capture_default_str();
  cmd->add_option("--min-ms", args->min_ms, "Shortest fixation kept, ms")->capture_default_str();
  cmd->add_option("--max-track-loss", args->max_track_loss_percent,
                  "Trials with more track loss (% of samples) are excluded")
      ->capture_default_str();
  cmd->add_option("--ss-type", args->ss_type, "Sums of squares of the between-subjects ANOVAs")
      ->check(CLI::IsMember({1, 2, 3}))
      ->capture_default_str();
  cmd->add_option("--max-accuracy-deg", args->max_accuracy_deg,
                  "Exclude subjects whose last validation's mean accuracy exceeds this, degrees "
                  "(default: the protocol's [quality] max_mean_accuracy_deg for a store; 0 = no "
                  "rule)")
      ->check(CLI::Range(0.0, 180.0));
  std::string measures;
  for (const auto& m : analysis::trial_measures())
    measures += (measures.empty() ? "" : ", ") + std::string(m.name);
  cmd->add_option("--measure", args->measure,
                  "Dependent variable of Tables 1-2 and Fig. 6, a trial_metrics.csv column: " +
                      measures + " (docs/analysis.md)")
      ->capture_default_str();
  cmd->add_option("--heatmap-sigma", args->heatmap_sigma_deg,
                  "Heat-map blob SD, degrees of visual angle")
      ->capture_default_str();
  cmd->add_option("--gaze-format", args->gaze_format, "Gaze files: auto, tsv, csv or asc")
      ->capture_default_str();
  cmd->add_option("--columns", args->columns,
                  "Generic CSV/TSV gaze columns: time=NAME[:s|ms|us],x=NAME,y=NAME[,valid=NAME]");
  cmd->add_flag("--json", args->json, "Print the summary as one JSON object on stdout");
  cmd->callback([args] { run_analyze(*args); });
}

}  // namespace persuade::app
