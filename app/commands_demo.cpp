// `persuade demo`: a complete virtual study through every real module
// (docs/demo.md). Wiring of the stages: protocols::run_virtual_study
// (stimuli, orders, sessions through the presenter and the emulated ISCAN
// chain), analysis::analyze_trials on the store read in memory (Tables 1-3,
// Fig. 6/7), analysis::write_demo_report (paper values, design, exclusions,
// parameters, confound check, Fig. 4), store::export_bids.
#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>

#include "cli_support.hpp"
#include "commands.hpp"
#include "filter_figures.hpp"
#include "persuade/analysis/demo_report.hpp"
#include "persuade/analysis/report.hpp"
#include "persuade/analysis/trial_source.hpp"
#include "persuade/core/atomic_output.hpp"
#include "persuade/core/error.hpp"
#include "persuade/store/export.hpp"
#include "persuade/store/store_reader.hpp"
#include "persuade/core/version.hpp"
#include "persuade/protocols/saliency_change.hpp"
#include "persuade/protocols/virtual_study.hpp"

namespace persuade::app {
namespace {
namespace fs = std::filesystem;

struct DemoArgs {
  std::string output = "persuade-demo";
  int subjects = 18;
  std::uint64_t seed = 1;
  bool realtime = false;
  bool json = false;
};

constexpr const char* kMarker = "persuade-demo.json";

// DIR must be absent, empty or a previous demo folder.
void check_output_dir(const fs::path& dir) {
  std::error_code ec;
  if (!fs::exists(dir, ec)) return;
  if (!fs::is_directory(dir, ec)) {
    throw InputError(SourceLocation{dir.string(), {}, {}},
                     "exists and is not a folder; choose another -o");
  }
  if (fs::is_empty(dir, ec) || fs::exists(dir / kMarker, ec)) return;
  throw InputError(SourceLocation{dir.string(), {}, {}},
                   "folder exists and is not a persuade demo folder; choose another -o");
}

std::string number(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::string command_line(const DemoArgs& a) {
  return "persuade demo -o " + a.output + " --subjects " + std::to_string(a.subjects) + " --seed " +
         std::to_string(a.seed) + (a.realtime ? " --realtime" : "");
}

analysis::DemoReportInput report_input(const DemoArgs& a,
                                       const protocols::VirtualStudyResult& study,
                                       const analysis::AnalysisSummary& summary) {
  analysis::DemoReportInput in;
  in.dir = a.output;
  in.command_line = command_line(a);
  in.program_version = std::string(version());
  in.tables = summary.tables;
  in.analysed_trials = summary.trials.size();
  in.excluded_trials = summary.excluded_trials;
  const auto& p = study.protocol;
  in.parameters = {
      {"seed", std::to_string(a.seed)},
      {"included subjects wanted", std::to_string(a.subjects)},
      {"pacing", a.realtime ? "real time (SteadyClock)" : "lock-step device time"},
      {"protocol", study.protocol_file.filename().string() + " (sha256 " + p.sha256 + ")"},
      {"display", p.display.to_string()},
      {"stimulus / blank / min. fixation",
       number(p.timing.stimulus_ms) + " ms / " + number(p.timing.blank_ms) + " ms / " +
           number(p.timing.fixation_min_ms) + " ms; drift check within " +
           number(p.timing.drift_tolerance_px) + " px"},
      {"calibration", std::to_string(p.calibration.tracker_points) + " tracker + " +
                          std::to_string(p.calibration.dense_points) + " dense points, " +
                          std::to_string(p.calibration.validation_points) +
                          " validation points within " + number(p.calibration.max_error_px) +
                          " px"},
      {"trials per subject",
       std::to_string(p.ordering.trials) + " (" + std::to_string(p.ordering.leading_fillers) +
           " leading fillers), order seed " + std::to_string(p.ordering.seed)},
      {"tracker",
       "in-process ISCAN emulator on a pty, 60 Hz, words x,y,pupil,seq -> iscan: driver"},
      {"subject model", study.subject_model},
      {"fixations", "paper detector: 15 deg/s, 15 px merge, 133 ms minimum, duration-weighted"},
  };
  for (const auto& s : p.image_sets) {
    in.parameters.push_back({"image set " + s.name, "lambda+ " + number(s.lambda_plus) +
                                                        ", lambda- " + number(s.lambda_minus) +
                                                        ", regions " + s.regions.front().name +
                                                        " / " + s.regions.back().name});
  }
  for (const auto& r : study.recruits) {
    analysis::DemoRecruit row;
    row.code = r.params.code;
    row.excluded = r.excluded;
    row.reason = r.exclusion_reason;
    row.order_slot = r.order_slot;
    row.reused = r.reused;
    const double px_per_deg = study.protocol.display.pixels_per_degree_at_centre();
    row.eye_noise_px = r.params.observer.noise_sd_deg * px_per_deg;
    row.target_error_px = r.params.observer.target_error_deg * px_per_deg;
    row.drift_px_per_s = r.params.observer.calibration_drift_deg_per_min * px_per_deg / 60;
    row.samples = r.samples;
    row.records_lost = r.records_lost;
    row.wall_seconds = r.wall_seconds;
    row.recalibrations = r.recalibrations;
    in.recruits.push_back(row);
  }
  return in;
}

// Every study image with every region's mask: one row of the confound check.
std::vector<analysis::DemoStimulus> confound_inputs(const protocols::StimulusManifest& m) {
  std::vector<analysis::DemoStimulus> out;
  for (const auto& img : m.images) {
    if (img.id.is_filler()) continue;
    for (const auto& [region, mask] : img.masks) {
      analysis::DemoStimulus s;
      s.image_set = img.id.image_set;
      s.region = region;
      s.method = img.id.method;
      if (img.id.method != Method::original) s.filtered_region = img.id.region;
      s.image_png = m.path_of(img.file);
      s.mask_png = m.path_of(mask.file);
      out.push_back(s);
    }
  }
  return out;
}

void run(const DemoArgs& a) {
  protocols::VirtualStudyOptions vo;
  vo.subjects = a.subjects;
  vo.seed = a.seed;
  vo.realtime = a.realtime;
  // Checked before DIR is created, so a refused run leaves nothing behind.
  vo.validate();
  const auto t_all = std::chrono::steady_clock::now();
  const fs::path dir = a.output;
  check_output_dir(dir);
  fs::create_directories(dir);
  write_file_atomically(dir / kMarker, nlohmann::json{{"command", command_line(a)},
                                                      {"program_version", std::string(version())}}
                                               .dump(2) +
                                           "\n");
  const auto progress = make_terminal_progress(a.json);
  vo.dir = dir;
  vo.progress = progress.get();
  const protocols::VirtualStudyResult study = protocols::run_virtual_study(vo);

  // Stage 4: analysis of the store, then the demo's own report.
  auto t0 = std::chrono::steady_clock::now();
  fs::remove_all(dir / "analysis-input");  // the scratch folder of earlier versions
  const auto trials = analysis::open_store_trials(study.store, study.stimuli_dir);
  analysis::AnalyzeOptions ao;
  ao.display = study.protocol.display;
  ao.study_note =
      "Virtual study (persuade demo): virtual observers, not people.\n" + trials->provenance();
  ao.command_line = command_line(a);
  const protocols::StimulusManifest manifest = protocols::read_manifest(study.stimuli_dir);
  ao.stimulus_figures = stimulus_report_figures(study.protocol, manifest);
  ao.quality.max_mean_accuracy_deg = study.protocol.quality.max_mean_accuracy_deg;
  const analysis::AnalysisSummary summary =
      analysis::analyze_trials(*trials, dir / "report", ao, *progress);
  analysis::DemoReportInput in = report_input(a, study, summary);
  in.stimuli = confound_inputs(manifest);
  for (const auto& f :
       protocols::render_saliency_change(study.protocol, dir / "figures", *progress)) {
    char caption[200];
    std::snprintf(caption, sizeof caption,
                  "%s, persuasion on %s: mean change %+.3g inside the ROI, %+.3g outside "
                  "(full colour = %.3g)",
                  f.image_set.c_str(), f.region.c_str(), f.roi_mean_change, f.outside_mean_change,
                  f.max_abs_change);
    in.figure4.push_back({caption, f.png});
  }
  // The front page shows the report's stimulus figures from DIR/figures.
  for (const analysis::ReportFigure& f : ao.stimulus_figures) {
    const fs::path png = dir / f.file;
    fs::create_directories(png.parent_path());
    write_file_atomically(png, f.png);
    const bool crops = png.filename().string().rfind("fig8-", 0) == 0;
    (crops ? in.figure8 : in.figure3).push_back({f.caption, png});
  }
  const double analysis_seconds = seconds_since(t0);

  // Stage 5: BIDS (rebuilt from the store every run).
  t0 = std::chrono::steady_clock::now();
  fs::remove_all(dir / "bids");
  store::BidsExportOptions bids_options;
  bids_options.authors = study.protocol.authors;
  bids_options.stimuli_dir = study.protocol.resolve(study.protocol.stimulus_dir);
  const auto bids = store::export_bids(study.store, dir / "bids", bids_options, progress.get());
  const double bids_seconds = seconds_since(t0);

  in.timings = {{"stimuli (build or reuse)", study.stimuli_seconds},
                {"orders", study.orders_seconds},
                {"sessions", study.sessions_seconds},
                {"analysis + figures", analysis_seconds},
                {"BIDS export", bids_seconds},
                {"total", seconds_since(t_all)}};
  in.reuse = {{"stimuli rebuilt", std::to_string(study.stimuli.rebuilt)},
              {"stimuli reused", std::to_string(study.stimuli.reused)},
              {"store reused", study.store_reused ? "yes" : "no (new session key)"}};
  const fs::path index = analysis::write_demo_report(in, *progress);

  int sessions_run = 0;
  std::int64_t lost = 0;
  for (const auto& r : study.recruits) {
    if (!r.reused) ++sessions_run;
    lost += r.records_lost;
  }
  if (a.json) {
    nlohmann::json j = nlohmann::json::parse(read_file(dir / "report" / "summary.json"));
    j["demo_dir"] = dir.string();
    j["index_html"] = index.string();
    j["included_subjects"] = study.included;
    j["excluded_subjects"] = study.excluded;
    j["sessions_run"] = sessions_run;
    j["records_lost"] = lost;
    j["bids_files"] = bids.files;
    j["wall_seconds"] = seconds_since(t_all);
    print_json(j);
    return;
  }
  std::printf("Virtual study: %d included, %d excluded (%d sessions run, %lld records lost)\n",
              study.included, study.excluded, sessions_run, static_cast<long long>(lost));
  for (const auto& c : summary.tables.fig6) {
    std::printf("  ROI fixation %%  %-10s %-10s %6.1f (SEM %.1f, n %zu)\n", c.image_set.c_str(),
                std::string(to_string(c.method)).c_str(), c.mean, c.sem, c.n);
  }
  std::printf("Report: %s\nBIDS: %s\nTime: %.1f s\n", index.string().c_str(),
              (dir / "bids").string().c_str(), seconds_since(t_all));
}

}  // namespace

void register_demo_commands(CLI::App& root) {
  auto args = std::make_shared<DemoArgs>();
  auto* cmd = root.add_subcommand(
      "demo",
      "A complete virtual study: stimuli, orders, sessions through the presenter and the "
      "emulated tracker, analysis, BIDS (docs/demo.md)");
  cmd->add_option("-o,--output", args->output, "Demo folder (reused by a second run)")
      ->capture_default_str();
  cmd->add_option("--subjects", args->subjects, "Included virtual subjects wanted (4 to 1000)")
      ->capture_default_str();
  cmd->add_option("--seed", args->seed, "Random seed of the virtual subjects")
      ->capture_default_str();
  cmd->add_flag("--realtime", args->realtime,
                "Pace sessions like real ones (about 2.5 min per subject) instead of device time");
  cmd->add_flag("--json", args->json, "Print the summary as one JSON object on stdout");
  cmd->callback([args] { run(*args); });
}

}  // namespace persuade::app
