// `persuade demo`: the foundation-stage virtual study (synthetic stimuli
// and gaze with a planted effect) analysed end to end. Wiring only; the work
// is in persuade::analysis::run_demo (analysis/demo.hpp).
#include <iostream>
#include <memory>

#include "cli_support.hpp"
#include "commands.hpp"
#include "persuade/analysis/demo.hpp"
#include "persuade/core/atomic_output.hpp"

namespace persuade::app {
namespace {

struct DemoArgs {
  std::string output = "persuade-demo";
  int subjects = 18;
  std::uint64_t seed = 1;
  bool no_effect = false;
  bool json = false;
};

void print_headline(const analysis::DemoResult& r) {
  const analysis::PaperTables& t = r.summary.tables;
  std::cout << "Synthetic study: " << r.study.subjects << " subjects, " << r.study.trials
            << " trials, " << r.study.gaze_samples << " gaze samples.\n";
  if (const auto* row =
          analysis::find_anova(t, analysis::Measure::roi_percent, analysis::Design::between,
                               "methods, all sets", "method")) {
    std::cout << "Table 1, methods on all sets: F(" << row->stats.df << ", " << row->stats.df_error
              << ") = " << row->stats.F << ", p = " << row->stats.p << '\n';
  }
  for (const auto& tt : t.table2) {
    if (tt.first == Method::original && tt.second == Method::persuasion) {
      std::cout << "Table 2, " << tt.image_set << " original vs persuasion: t(" << tt.df
                << ") = " << tt.t << ", p = " << tt.p << '\n';
    }
  }
  std::cout << "Report: " << r.report_index.string() << '\n';
}

void run(const DemoArgs& a) {
  analysis::DemoOptions options;
  options.study.subjects = a.subjects;
  options.study.seed = a.seed;
  if (a.no_effect) options.study.effect = analysis::PlantedEffect::none();
  options.analysis.command_line = "persuade demo -o " + a.output + " --subjects " +
                                  std::to_string(a.subjects) + " --seed " + std::to_string(a.seed) +
                                  (a.no_effect ? " --no-effect" : "");
  const auto progress = make_terminal_progress(a.json);
  const analysis::DemoResult result = analysis::run_demo(a.output, options, *progress);
  if (a.json) {
    nlohmann::json j = nlohmann::json::parse(read_file(result.summary.report_dir / "summary.json"));
    j["report_dir"] = result.summary.report_dir.string();
    j["study_dir"] = result.study.trials_csv.parent_path().string();
    j["gaze_samples"] = result.study.gaze_samples;
    print_json(j);
    return;
  }
  print_headline(result);
}

}  // namespace

void register_demo_commands(CLI::App& root) {
  auto args = std::make_shared<DemoArgs>();
  auto* cmd = root.add_subcommand(
      "demo",
      "Generate a synthetic 18-subject study with a planted effect and analyse it (docs/demo.md)");
  cmd->add_option("-o,--output", args->output, "Demo folder")->capture_default_str();
  cmd->add_option("--subjects", args->subjects, "Virtual subjects (>= 2)")->capture_default_str();
  cmd->add_option("--seed", args->seed, "Random seed (same seed, same study)")
      ->capture_default_str();
  cmd->add_flag("--no-effect", args->no_effect,
                "Plant no effect: every method draws the same share of fixations to the ROI");
  cmd->add_flag("--json", args->json, "Print the summary as one JSON object on stdout");
  cmd->callback([args] { run(*args); });
}

}  // namespace persuade::app
