#pragma once
// `persuade analyze STORE`: the recording store feeds the same trials table
// as TRIALS.csv. This writes, from a store, a TRIALS.csv (one row per
// complete trial of every included subject, fillers left out, exactly one
// attempt per position) and one gaze TSV per session (device time,
// calibrated screen pixels), so analyze_trials() runs on it unchanged.
#include <filesystem>
#include <string>

namespace persuade::analysis {

struct StoreTrialsExport {
  std::filesystem::path trials_csv;
  std::size_t trials = 0;
  std::size_t sessions = 0;
  /// Provenance of the store for the report: study, protocol hash and
  /// version, seeds, program version, stimulus hashes (one line each).
  std::string provenance;
};

/// `stimuli` is the folder the store's stimulus and mask paths are relative
/// to (the protocol's stimulus folder). Throws InputError for a store that
/// cannot be read, a stimulus or mask file that is missing or whose SHA-256
/// differs from the one recorded, or a store without complete study trials.
StoreTrialsExport export_store_trials(const std::filesystem::path& store,
                                      const std::filesystem::path& stimuli,
                                      const std::filesystem::path& out_dir);

}  // namespace persuade::analysis
