#pragma once
// Builds small, fully populated recording stores for the store tests.
#include <cstdint>
#include <filesystem>
#include <string>

#include "persuade/store/recording_store.hpp"

namespace persuade::store::testing {

StudyInfo make_study();
SubjectRecord make_subject(const std::string& code, std::int64_t order_index);
CalibrationRecord make_calibration(std::int64_t session_id, TimeUs t_us);
ValidationRecord make_validation(std::int64_t session_id, std::int64_t calibration_id, TimeUs t_us);
TrialRecord make_trial(const std::string& subject, std::int64_t session_id, int position,
                       TimeUs onset_us);
/// Sample i of a 60 Hz recording: deterministic values, every 7th track loss.
GazeSample make_sample(std::int64_t i);

/// What populate() wrote, for the tests to compare against.
struct PopulatedStore {
  std::int64_t session_s01 = 0;
  std::int64_t session_s02 = 0;
  std::int64_t samples_per_session = 0;
  std::int64_t trial_rerun_first = 0;   ///< S01 position 2, attempt 1 (incomplete)
  std::int64_t trial_rerun_second = 0;  ///< S01 position 2, attempt 2 (complete)
};

/// Subjects S01 (included) and S02 (excluded at validation, with a reason),
/// one session each with calibration, validation, 600 samples at 60 Hz (10 s),
/// three trials of S01 (position 2 run twice), messages.
/// `tracker_uri`: the sessions' tracker ("pupil://..." to export confidence).
PopulatedStore populate(RecordingStore& store, const std::string& tracker_uri = "sim:");

/// Creates `path` and populates it; closes the store.
PopulatedStore make_populated_store(const std::filesystem::path& path,
                                    const std::string& tracker_uri = "sim:");

}  // namespace persuade::store::testing
