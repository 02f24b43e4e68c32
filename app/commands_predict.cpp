// persuade predict: virtual observers on a protocol's stimuli (docs/observers.md).
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>

#include "cli_support.hpp"
#include "commands.hpp"
#include "persuade/core/error.hpp"
#include "persuade/protocols/predict.hpp"
#include "persuade/protocols/protocol.hpp"
#include "persuade/protocols/stimuli.hpp"

namespace persuade::app {
namespace {

using protocols::ContrastPrediction;
using protocols::PredictResult;

nlohmann::json number_or_null(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}

nlohmann::json prediction_json(const PredictResult& r) {
  nlohmann::json cells = nlohmann::json::array();
  for (const auto& c : r.cells) {
    nlohmann::json per_observer = nlohmann::json::array();
    for (double v : c.roi_percent) per_observer.push_back(number_or_null(v));
    cells.push_back(
        {{"image_set", c.image_set},
         {"method", to_string(c.method)},
         {"region", c.region.empty() ? nlohmann::json(nullptr) : nlohmann::json(c.region)},
         {"roi_percent", number_or_null(c.mean_percent)},
         {"ci95", {number_or_null(c.ci_low), number_or_null(c.ci_high)}},
         {"per_observer", per_observer}});
  }
  nlohmann::json contrasts = nlohmann::json::array();
  for (const auto& c : r.contrasts) {
    contrasts.push_back(
        {{"image_set", c.image_set},
         {"region", c.region.empty() ? nlohmann::json(nullptr) : nlohmann::json(c.region)},
         {"a", to_string(c.a)},
         {"b", to_string(c.b)},
         {"mean_diff", number_or_null(c.mean_diff)},
         {"ci95", {number_or_null(c.ci_low), number_or_null(c.ci_high)}},
         {"t", number_or_null(c.t)},
         {"p", number_or_null(c.p)},
         {"d_z", number_or_null(c.d_z)},
         {"n_required", number_or_null(c.n_required)},
         {"n_required_subjects", std::isfinite(c.n_required) ? nlohmann::json(static_cast<long>(
                                                                   std::ceil(c.n_required - 1e-9)))
                                                             : nlohmann::json(nullptr)}});
  }
  return {{"observers", r.observers}, {"rate_hz", r.rate_hz}, {"stimulus_ms", r.stimulus_ms},
          {"seconds", r.seconds},     {"cells", cells},       {"contrasts", contrasts}};
}

std::string subjects_text(double n) {
  if (!std::isfinite(n)) return "never";
  return std::to_string(static_cast<long>(std::ceil(n - 1e-9)));
}

std::string cell_text(const protocols::CellPrediction* c) {
  if (c == nullptr) return "-";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%5.1f [%4.1f, %4.1f]", c->mean_percent, c->ci_low, c->ci_high);
  return buf;
}

void print_prediction(const protocols::Protocol& protocol, const PredictResult& r) {
  std::printf(
      "Predicted ROI fixation share (%% of fixation time; mean [95%% CI] over %d observers)\n",
      r.observers);
  std::printf("%-12s %-8s %-20s %-20s %-20s\n", "image set", "region", "original", "gaussian",
              "persuasion");
  for (const auto& set : protocol.image_sets) {
    std::vector<std::string> regions;
    for (const auto& region : set.regions) regions.push_back(region.name);
    regions.push_back("");
    for (const auto& region : regions) {
      std::printf("%-12s %-8s %-20s %-20s %-20s\n", set.name.c_str(),
                  region.empty() ? "(both)" : region.c_str(),
                  cell_text(r.cell(set.name, Method::original, region)).c_str(),
                  cell_text(r.cell(set.name, Method::gaussian, region)).c_str(),
                  cell_text(r.cell(set.name, Method::persuasion, region)).c_str());
    }
  }
  std::printf(
      "\nPredicted paired differences (percentage points) and real subjects needed\n"
      "(paired two-sided t-test, 80 %% power, alpha 0.05, effect d_z of the virtual observers)\n");
  std::printf("%-12s %-8s %-24s %-22s %7s %8s %9s\n", "image set", "region", "contrast",
              "difference [95% CI]", "d_z", "p", "subjects");
  for (const ContrastPrediction& c : r.contrasts) {
    const std::string name = std::string(to_string(c.a)) + " - " + std::string(to_string(c.b));
    char diff[64];
    std::snprintf(diff, sizeof diff, "%+5.1f [%+5.1f, %+5.1f]", c.mean_diff, c.ci_low, c.ci_high);
    std::printf("%-12s %-8s %-24s %-22s %7.2f %8.2g %9s\n", c.image_set.c_str(),
                c.region.empty() ? "(both)" : c.region.c_str(), name.c_str(), diff, c.d_z, c.p,
                subjects_text(c.n_required).c_str());
  }
  std::printf("\n%d observers in %.1f s (gaze at %.0f Hz, %.0f ms per image)\n", r.observers,
              r.seconds, r.rate_hz, r.stimulus_ms);
}

void print_sweep(const protocols::Protocol& protocol,
                 const std::vector<protocols::SweepPoint>& points) {
  std::printf(
      "ROI fixation share by filter strength (%%, mean over regions; subjects needed for 80 %% "
      "power)\n");
  std::printf("%-8s %-12s %9s %9s %11s %16s %16s\n", "lambda+", "image set", "original", "gaussian",
              "persuasion", "pers-orig (n)", "pers-gauss (n)");
  for (const auto& point : points) {
    const auto& r = point.prediction;
    for (const auto& set : protocol.image_sets) {
      const auto* o = r.cell(set.name, Method::original, "");
      const auto* g = r.cell(set.name, Method::gaussian, "");
      const auto* p = r.cell(set.name, Method::persuasion, "");
      const auto* po = r.contrast(set.name, "", Method::persuasion, Method::original);
      const auto* pg = r.contrast(set.name, "", Method::persuasion, Method::gaussian);
      char po_text[48] = "-", pg_text[48] = "-";
      if (po)
        std::snprintf(po_text, sizeof po_text, "%+5.1f (%s)", po->mean_diff,
                      subjects_text(po->n_required).c_str());
      if (pg)
        std::snprintf(pg_text, sizeof pg_text, "%+5.1f (%s)", pg->mean_diff,
                      subjects_text(pg->n_required).c_str());
      std::printf("%-8.3g %-12s %9.1f %9.1f %11.1f %16s %16s\n", point.lambda_plus,
                  set.name.c_str(), o ? o->mean_percent : NAN, g ? g->mean_percent : NAN,
                  p ? p->mean_percent : NAN, po_text, pg_text);
    }
  }
}

}  // namespace

void register_predict_commands(CLI::App& root) {
  struct Options {
    std::string file;
    int observers = 18;
    std::uint64_t seed = 1;
    std::string stimuli;
    std::string sweep;
    std::string backend = "egl";
    bool json = false;
  };
  auto opts = std::make_shared<Options>();
  auto* cmd = root.add_subcommand(
      "predict",
      "Predict attention with virtual observers: ROI fixation share per image set and method, "
      "and the subjects a study needs");
  cmd->add_option("PROTOCOL", opts->file, "Protocol file (TOML)")->required();
  cmd->add_option("--observers", opts->observers, "Virtual observers (at least 2)")
      ->capture_default_str();
  cmd->add_option("--seed", opts->seed, "Seed of the observer population")->capture_default_str();
  cmd->add_option(
      "--stimuli", opts->stimuli,
      "Stimulus folder, built when needed (default: the protocol's [stimuli].directory)");
  cmd->add_option(
      "--sweep", opts->sweep,
      "Sweep filter strength: lambda-plus=FROM:TO:STEP (lambda- clamped to <= lambda+); "
      "stimuli cached per value under STIMULI/sweep/");
  cmd->add_option("--backend", opts->backend, "GL backend: egl (no display) or glfw")
      ->capture_default_str();
  cmd->add_flag("--json", opts->json, "Print one JSON object on stdout");
  cmd->callback([opts] {
    // Validate the cheap things before any work.
    std::optional<protocols::SweepSpec> sweep;
    if (!opts->sweep.empty()) sweep = protocols::parse_sweep(opts->sweep);
    if (opts->observers < 2) throw InputError("--observers: at least 2 observers are needed");
    const auto protocol = protocols::load_protocol(opts->file);
    auto progress = make_terminal_progress(opts->json);
    protocols::BuildOptions build;
    build.directory = opts->stimuli.empty() ? protocol.resolve(protocol.stimulus_dir)
                                            : std::filesystem::path(opts->stimuli);
    build.gl_backend = opts->backend;
    build.progress = progress.get();
    protocols::PredictOptions options;
    options.observers = opts->observers;
    options.seed = opts->seed;
    options.progress = progress.get();

    if (sweep) {
      const auto points =
          protocols::sweep_lambda_plus(protocol, *sweep, build.directory / "sweep", build, options);
      if (opts->json) {
        nlohmann::json list = nlohmann::json::array();
        for (const auto& p : points) {
          auto j = prediction_json(p.prediction);
          j["lambda_plus"] = p.lambda_plus;
          j["stimuli"] = p.stimuli.string();
          list.push_back(std::move(j));
        }
        print_json({{"protocol", opts->file},
                    {"seed", opts->seed},
                    {"sweep", {{"parameter", sweep->parameter}, {"values", sweep->values()}}},
                    {"points", list}});
        return;
      }
      print_sweep(protocol, points);
      return;
    }
    protocols::BuildReport report;
    const auto manifest = protocols::build_stimuli(protocol, build, &report);
    const auto result = protocols::predict_attention(protocol, manifest, options);
    if (opts->json) {
      auto j = prediction_json(result);
      j["protocol"] = opts->file;
      j["seed"] = opts->seed;
      j["stimuli"] = manifest.directory.string();
      print_json(j);
      return;
    }
    std::printf("stimuli: %s (%d rebuilt, %d reused)\n\n", manifest.directory.c_str(),
                report.rebuilt, report.reused);
    print_prediction(protocol, result);
  });
}

}  // namespace persuade::app
