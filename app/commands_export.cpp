// persuade export bids|csv STORE -o DIR and export trials STORE -o TRIALS.csv:
// wiring only; the exporters live in store/src/ and
// analysis/trial_source.hpp.
#include <iostream>

#include "cli_support.hpp"
#include "commands.hpp"
#include "persuade/analysis/trial_source.hpp"
#include "persuade/core/error.hpp"
#include "persuade/store/export.hpp"
#include "persuade/store/store_reader.hpp"
#include "persuade/protocols/protocol.hpp"

namespace persuade::app {
namespace {

struct ExportArgs {
  std::string store;
  std::string out;
  bool json = false;
  bool quiet = false;
};

void add_common_options(CLI::App* cmd, ExportArgs& args) {
  cmd->add_option("STORE", args.store, "Recording store (.persuade SQLite file)")->required();
  cmd->add_option("-o,--output", args.out,
                  "Output folder (must not exist, or be empty); written atomically")
      ->required();
  cmd->add_flag("--json", args.json, "Print the summary as one JSON object on stdout");
  cmd->add_flag("-q,--quiet", args.quiet, "No progress line on stderr");
}

void print_summary(const char* format, const ExportArgs& args, const store::ExportSummary& s) {
  if (args.json) {
    print_json({{"format", format},
                {"store", args.store},
                {"output", args.out},
                {"subjects", s.subjects},
                {"trials", s.trials},
                {"samples", s.samples},
                {"messages", s.messages},
                {"files", s.files}});
    return;
  }
  std::cout << "exported " << s.subjects << " subjects, " << s.trials << " trials, " << s.samples
            << " samples, " << s.messages << " messages to " << args.out << " (" << format << ", "
            << s.files << " files)\n";
}

// What the BIDS export takes from the store's protocol and folder unless
// given: the protocol's [study] authors, and the stimuli beside the store.
store::BidsExportOptions with_store_defaults(store::BidsExportOptions options,
                                             const std::string& store_path, bool no_stimuli) {
  const auto study = store::StoreReader(store_path).study();
  if (options.authors.empty() && !study.protocol_text.empty()) {
    // Only the authors are wanted: a recorded text that is not a whole
    // protocol (a store written by a test or a tool) gives none.
    try {
      options.authors =
          protocols::parse_protocol(study.protocol_text, store_path + " (protocol)").authors;
    } catch (const InputError&) {
    }
  }
  const std::filesystem::path beside = std::filesystem::path(store_path).parent_path() / "stimuli";
  if (no_stimuli) {
    options.stimuli_dir.clear();
  } else if (options.stimuli_dir.empty() && std::filesystem::is_directory(beside)) {
    options.stimuli_dir = beside;
  }
  return options;
}

}  // namespace

void register_export_commands(CLI::App& root) {
  auto* group = root.add_subcommand("export", "Export a recording store (BIDS eye tracking, CSV)");
  group->require_subcommand(1);

  auto bids_args = std::make_shared<ExportArgs>();
  auto bids_options = std::make_shared<store::BidsExportOptions>();
  auto* bids = group->add_subcommand(
      "bids", "BIDS >= 1.11 eye-tracking dataset: one run per complete trial (docs/store.md)");
  add_common_options(bids, *bids_args);
  bids->add_option("--task", bids_options->task_label, "BIDS task label (letters and digits)")
      ->capture_default_str();
  bids->add_flag("--include-excluded", bids_options->include_excluded_subjects,
                 "Also export subjects excluded at validation");
  bids->add_option("--author", bids_options->authors,
                   "An author for dataset_description.json (repeat; default: the protocol's "
                   "[study] authors)");
  bids->add_option("--stimuli", bids_options->stimuli_dir,
                   "Stimulus folder to copy into stimuli/ (default: 'stimuli' beside the store)");
  auto no_stimuli = std::make_shared<bool>(false);
  bids->add_flag("--no-stimuli", *no_stimuli, "Do not copy the stimuli");
  bids->callback([bids_args, bids_options, no_stimuli] {
    auto progress = make_terminal_progress(bids_args->quiet || bids_args->json);
    const auto options = with_store_defaults(*bids_options, bids_args->store, *no_stimuli);
    const auto summary =
        store::export_bids(bids_args->store, bids_args->out, options, progress.get());
    print_summary("bids", *bids_args, summary);
  });

  auto csv_args = std::make_shared<ExportArgs>();
  auto* csv = group->add_subcommand(
      "csv",
      "Long-format CSV (subjects, sessions, trials, samples, messages, calibration, "
      "validation) for R / pandas / JASP");
  add_common_options(csv, *csv_args);
  csv->callback([csv_args] {
    auto progress = make_terminal_progress(csv_args->quiet || csv_args->json);
    const auto summary = store::export_csv(csv_args->store, csv_args->out, progress.get());
    print_summary("csv", *csv_args, summary);
  });

  struct TrialsArgs {
    std::string store, out, stimuli;
    bool json = false;
  };
  auto trials_args = std::make_shared<TrialsArgs>();
  auto* trials = group->add_subcommand(
      "trials",
      "The store's study trials as a TRIALS.csv for 'persuade analyze' (gaze TSVs beside it)");
  trials->add_option("STORE", trials_args->store, "Recording store")->required();
  trials->add_option("-o,--output", trials_args->out,
                     "TRIALS.csv to write; gaze-session-N.tsv files go beside it")
      ->required();
  trials->add_option("--stimuli", trials_args->stimuli,
                     "The stimulus folder (default: 'stimuli' beside the store)");
  trials->add_flag("--json", trials_args->json, "Print the summary as one JSON object on stdout");
  trials->callback([trials_args] {
    const std::filesystem::path store = trials_args->store;
    const std::filesystem::path stimuli = trials_args->stimuli.empty()
                                              ? store.parent_path() / "stimuli"
                                              : std::filesystem::path(trials_args->stimuli);
    const std::size_t n = analysis::export_store_trials(store, stimuli, trials_args->out);
    if (trials_args->json) {
      print_json({{"format", "trials"},
                  {"store", trials_args->store},
                  {"output", trials_args->out},
                  {"trials", n}});
      return;
    }
    std::cout << "exported " << n << " trials to " << trials_args->out << '\n';
  });
}

}  // namespace persuade::app
