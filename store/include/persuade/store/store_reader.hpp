#pragma once
// The reading side of the recording store, used by the analysis, the session
// runner (--resume) and the exporters. Opens the file read-only; it may be
// read while a RecordingStore writes it (WAL readers see the last commit).
//
// Opening checks, in order, each failure an InputError naming the file:
//   "<path>: cannot open recording store (No such file or directory)"
//   "<path>: not a recording store (file is not an SQLite database)"
//   "<path>: corrupt recording store (<first problem SQLite reports>)"
//   "<path>: not a persuade recording store (schema version 0)"
//   "<path>: store schema version N is not supported (this program reads version 1)"
//
// Thread safety: one StoreReader per thread (it owns one SQLite connection).
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "persuade/core/gaze.hpp"
#include "persuade/store/records.hpp"

namespace persuade::store {

/// How thoroughly open() checks the file. quick: PRAGMA quick_check (reads
/// every page, O(file size)); full: PRAGMA integrity_check (also checks
/// indexes against tables); none: header and schema version only.
enum class IntegrityCheck { none, quick, full };

/// True when `path` is a regular file starting with the SQLite header, i.e.
/// something to open with StoreReader rather than a CSV/TSV (lets
/// `persuade analyze STORE|TRIALS.csv` tell its inputs apart by content).
bool looks_like_recording_store(const std::filesystem::path& path);

/// Row counts of a store (for `persuade store info` and status lines).
struct StoreCounts {
  std::int64_t subjects = 0;
  std::int64_t included_subjects = 0;
  std::int64_t sessions = 0;
  std::int64_t trial_attempts = 0;
  std::int64_t complete_trials = 0;  ///< complete_trials(true).size()
  std::int64_t samples = 0;
  std::int64_t messages = 0;
  std::int64_t calibrations = 0;
  std::int64_t validations = 0;
};

class StoreReader {
 public:
  explicit StoreReader(const std::filesystem::path& path,
                       IntegrityCheck check = IntegrityCheck::quick);
  ~StoreReader();
  StoreReader(StoreReader&&) noexcept;
  StoreReader& operator=(StoreReader&&) noexcept;

  const std::filesystem::path& path() const;
  const StudyInfo& study() const;

  /// All subjects, in order of creation.
  std::vector<SubjectRecord> subjects() const;
  std::optional<SubjectRecord> subject(const std::string& code) const;
  /// Subjects with status included.
  std::int64_t included_subject_count() const;

  /// Sessions of one subject (or all when empty), by subject then number.
  std::vector<SessionRecord> sessions(const std::string& subject_code = {}) const;
  std::optional<SessionRecord> session(std::int64_t session_id) const;

  /// Every trial attempt (of one subject, or all when empty), ordered by
  /// subject, position, attempt.
  std::vector<TrialRecord> trial_attempts(const std::string& subject_code = {}) const;
  /// Exactly one record per (subject, position): the last attempt whose
  /// status is complete; positions without a complete attempt are left out.
  /// Only included subjects unless `include_excluded_subjects`.
  std::vector<TrialRecord> complete_trials(bool include_excluded_subjects = false) const;
  /// The first position of `subject_code` without a complete or excluded
  /// attempt (where a resumed run continues); nullopt when all of
  /// 1..max recorded position are done. Positions never begun are not
  /// known to the store: the runner compares with its order length.
  std::optional<int> first_unfinished_position(const std::string& subject_code) const;
  std::optional<TrialRecord> trial(std::int64_t trial_id) const;

  /// Samples of a session with from_us <= device_time < to_us, by time.
  GazeTrace samples(std::int64_t session_id, TimeUs from_us = INT64_MIN,
                    TimeUs to_us = INT64_MAX) const;
  /// The same with every stored field.
  std::vector<GazeSample> raw_samples(std::int64_t session_id, TimeUs from_us = INT64_MIN,
                                      TimeUs to_us = INT64_MAX) const;
  /// The samples of one trial attempt: its session, onset <= t < offset (or
  /// to the session's last sample while the offset is unknown).
  GazeTrace trial_samples(const TrialRecord& trial) const;
  /// Streams the samples of a session (same range and order as raw_samples)
  /// without holding them all in memory.
  void for_each_sample(std::int64_t session_id, TimeUs from_us, TimeUs to_us,
                       const std::function<void(const GazeSample&)>& visit) const;
  std::int64_t sample_count(std::int64_t session_id) const;

  /// Messages of a session by device time; only those of `trial_id` if given.
  std::vector<MessageRecord> messages(std::int64_t session_id,
                                      std::optional<std::int64_t> trial_id = std::nullopt) const;

  std::vector<CalibrationRecord> calibrations(std::int64_t session_id) const;
  std::vector<ValidationRecord> validations(std::int64_t session_id) const;

  StoreCounts counts() const;

  /// Runs PRAGMA integrity_check; returns "ok" or the problems, one per line.
  std::string integrity_check() const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace persuade::store
