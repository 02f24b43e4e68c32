#pragma once
// Exports of a recording store (docs/store.md lists every file and column).
//
// Both write into a temporary sibling directory "<dir>.tmp-<pid>" and rename
// it onto `out_dir` at the end, so a failure leaves nothing behind. `out_dir`
// must not exist or be an empty directory (InputError otherwise).
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "persuade/core/progress.hpp"

namespace persuade::store {

struct ExportSummary {
  std::int64_t subjects = 0;
  std::int64_t trials = 0;
  std::int64_t samples = 0;
  std::int64_t messages = 0;
  std::int64_t files = 0;
};

struct BidsExportOptions {
  std::string task_label = "freeviewing";  ///< BIDS task-<label>
  bool include_excluded_subjects = false;
  /// dataset_description.json Authors (BIDS recommends them); none: left out.
  std::vector<std::string> authors;
  /// The stimulus folder the store's stimulus and mask paths are relative
  /// to: each one used is copied into the dataset's stimuli/ (checked
  /// against the SHA-256 the store recorded), so every events.tsv
  /// stim_file resolves. Empty: no stimuli/ folder.
  std::filesystem::path stimuli_dir;
};

/// BIDS >= 1.11 eye tracking (BEP020): one run per complete trial,
/// sub-<id>/ses-<n>/beh/sub-<id>_ses-<n>_task-<task>_run-<position>_recording-eye1_physio.tsv.gz
/// + .json, *_physioevents.tsv.gz + .json (messages), *_events.tsv + .json
/// (the trial, StimulusPresentation), dataset_description.json,
/// participants.tsv + .json. Throws InputError for an unreadable store,
/// RunError for a write failure.
ExportSummary export_bids(const std::filesystem::path& store_path,
                          const std::filesystem::path& out_dir,
                          const BidsExportOptions& options = {}, Progress* progress = nullptr);

/// Long-format CSV for R / pandas / JASP: subjects.csv, sessions.csv,
/// trials.csv (every attempt, with `analysed` 0/1), samples.csv, messages.csv,
/// calibration.csv, validation.csv.
ExportSummary export_csv(const std::filesystem::path& store_path,
                         const std::filesystem::path& out_dir, Progress* progress = nullptr);

}  // namespace persuade::store
