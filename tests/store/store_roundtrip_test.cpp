// Every table of the recording store written and read back field by field.
#include <gtest/gtest.h>

#include <cmath>

#include "persuade/core/error.hpp"
#include "persuade/store/recording_store.hpp"
#include "persuade/store/store_reader.hpp"
#include "store_fixture.hpp"
#include "test_support.hpp"

namespace persuade::store {
namespace {
using persuade::testing::TempDir;
using namespace persuade::store::testing;

// Doubles must come back bit for bit; NaN stays NaN.
void expect_same(double expected, double actual, const char* what) {
  if (std::isnan(expected)) {
    EXPECT_TRUE(std::isnan(actual)) << what;
  } else {
    EXPECT_EQ(expected, actual) << what;
  }
}

class StoreRoundTrip : public ::testing::Test {
 protected:
  void SetUp() override { written = make_populated_store(path); }
  TempDir dir;
  std::filesystem::path path = dir / "study.persuade";
  PopulatedStore written;
};

TEST_F(StoreRoundTrip, StudyComesBackAsWritten) {
  const StoreReader reader(path);
  const StudyInfo expected = make_study();
  const StudyInfo& s = reader.study();
  EXPECT_EQ(s.name, expected.name);
  EXPECT_EQ(s.protocol_hash, expected.protocol_hash);
  EXPECT_EQ(s.protocol_version, expected.protocol_version);
  EXPECT_EQ(s.program_version, expected.program_version);
  EXPECT_EQ(s.seeds, expected.seeds);  // includes 2^64 - 1
  EXPECT_EQ(s.created_unix_s, expected.created_unix_s);
  EXPECT_EQ(s.display.to_string(), expected.display.to_string());
  EXPECT_EQ(s.protocol_text, expected.protocol_text);
}

TEST_F(StoreRoundTrip, SubjectsKeepStatusReasonAndOrder) {
  const StoreReader reader(path);
  const auto subjects = reader.subjects();
  ASSERT_EQ(subjects.size(), 2u);
  EXPECT_EQ(subjects[0].code, "S01");
  EXPECT_EQ(subjects[0].status, SubjectStatus::included);
  EXPECT_EQ(subjects[0].order_index, 0);
  EXPECT_EQ(subjects[0].created_unix_s, 1765677700);
  EXPECT_EQ(subjects[1].code, "S02");
  EXPECT_EQ(subjects[1].status, SubjectStatus::excluded);
  EXPECT_EQ(subjects[1].exclusion_reason, "validation failed 3 times");
  EXPECT_EQ(subjects[1].order_index, 1);
  EXPECT_EQ(reader.included_subject_count(), 1);
  EXPECT_FALSE(reader.subject("S99").has_value());
}

TEST_F(StoreRoundTrip, SessionsAreNumberedPerSubject) {
  const StoreReader reader(path);
  const auto sessions = reader.sessions();
  ASSERT_EQ(sessions.size(), 2u);
  EXPECT_EQ(sessions[0].id, written.session_s01);
  EXPECT_EQ(sessions[0].subject_code, "S01");
  EXPECT_EQ(sessions[0].number, 1);
  EXPECT_EQ(sessions[0].tracker_uri, "sim:");
  EXPECT_EQ(sessions[0].sampling_rate_hz, 60.0);
  EXPECT_EQ(sessions[0].recorded_eye, "right");
  EXPECT_EQ(sessions[0].started_unix_ms, 1765677800000);
  EXPECT_GT(sessions[0].ended_unix_ms, 0);
  EXPECT_EQ(sessions[1].recorded_eye, "left");
  EXPECT_EQ(sessions[1].number, 1);
  EXPECT_EQ(sessions[1].ended_unix_ms, 0);  // never ended
}

TEST_F(StoreRoundTrip, CalibrationPointsFitAndResidualsRoundTrip) {
  const StoreReader reader(path);
  const auto calibrations = reader.calibrations(written.session_s01);
  ASSERT_EQ(calibrations.size(), 1u);
  const CalibrationRecord expected = make_calibration(written.session_s01, 100'000);
  const CalibrationRecord& c = calibrations[0];
  EXPECT_EQ(c.device_time_us, expected.device_time_us);
  EXPECT_EQ(c.model, "poly2");
  EXPECT_EQ(c.map_json, expected.map_json);
  ASSERT_EQ(c.coefficients_x.size(), expected.coefficients_x.size());
  for (std::size_t i = 0; i < c.coefficients_x.size(); ++i) {
    expect_same(expected.coefficients_x[i], c.coefficients_x[i], "coefficients_x");
    expect_same(expected.coefficients_y[i], c.coefficients_y[i], "coefficients_y");
  }
  ASSERT_EQ(c.points.size(), 13u);
  for (std::size_t i = 0; i < 13; ++i) {
    EXPECT_EQ(c.points[i].target_x_px, expected.points[i].target_x_px);
    EXPECT_EQ(c.points[i].target_y_px, expected.points[i].target_y_px);
    EXPECT_EQ(c.points[i].raw_x, expected.points[i].raw_x);
    EXPECT_EQ(c.points[i].raw_y, expected.points[i].raw_y);
    EXPECT_EQ(c.points[i].fitted_x_px, expected.points[i].fitted_x_px);
    EXPECT_EQ(c.points[i].fitted_y_px, expected.points[i].fitted_y_px);
    EXPECT_EQ(c.points[i].residual_px, expected.points[i].residual_px);
    EXPECT_EQ(c.points[i].samples_used, expected.points[i].samples_used);
  }
  EXPECT_EQ(c.mean_residual_px, expected.mean_residual_px);
  EXPECT_EQ(c.max_residual_px, 1.75);
}

TEST_F(StoreRoundTrip, ValidationPointsIncludingRedoneOnesRoundTrip) {
  const StoreReader reader(path);
  const auto validations = reader.validations(written.session_s01);
  ASSERT_EQ(validations.size(), 1u);
  const ValidationRecord expected = make_validation(written.session_s01, 1, 200'000);
  const ValidationRecord& v = validations[0];
  EXPECT_TRUE(v.passed);
  EXPECT_EQ(v.threshold_px, 30.0);
  EXPECT_EQ(v.device_time_us, 200'000);
  ASSERT_TRUE(v.calibration_id.has_value());
  ASSERT_EQ(v.points.size(), 17u);
  for (std::size_t i = 0; i < 17; ++i) {
    const auto& e = expected.points[i];
    const auto& a = v.points[i];
    EXPECT_EQ(a.point_index, e.point_index);
    EXPECT_EQ(a.attempt, e.attempt);
    EXPECT_EQ(a.target_x_px, e.target_x_px);
    EXPECT_EQ(a.target_y_px, e.target_y_px);
    EXPECT_EQ(a.accuracy_px, e.accuracy_px);
    EXPECT_EQ(a.accuracy_deg, e.accuracy_deg);
    EXPECT_EQ(a.precision_rms_s2s_px, e.precision_rms_s2s_px);
    EXPECT_EQ(a.precision_rms_s2s_deg, e.precision_rms_s2s_deg);
    EXPECT_EQ(a.precision_sd_px, e.precision_sd_px);
    EXPECT_EQ(a.precision_sd_deg, e.precision_sd_deg);
    EXPECT_EQ(a.precision_bcea_px2, e.precision_bcea_px2);
    EXPECT_EQ(a.precision_bcea_deg2, e.precision_bcea_deg2);
    EXPECT_EQ(a.data_loss, e.data_loss);
    EXPECT_EQ(a.passed, e.passed);
  }
  EXPECT_EQ(v.points[16].point_index, 3);
  EXPECT_EQ(v.points[16].attempt, 2);
  EXPECT_FALSE(reader.validations(written.session_s02)[0].passed);
}

TEST_F(StoreRoundTrip, TrialAttemptsKeepEveryField) {
  const StoreReader reader(path);
  const auto attempts = reader.trial_attempts("S01");
  ASSERT_EQ(attempts.size(), 4u);
  const TrialRecord expected = make_trial("S01", written.session_s01, 3, 8'000'000);
  const TrialRecord& t = attempts[3];
  EXPECT_EQ(t.subject_code, "S01");
  EXPECT_EQ(t.session_id, written.session_s01);
  EXPECT_EQ(t.position, 3);
  EXPECT_EQ(t.image_set, "golfball");
  EXPECT_EQ(t.method, Method::persuasion);
  EXPECT_EQ(t.region, "left");
  EXPECT_FALSE(t.filler);
  EXPECT_EQ(t.image, expected.image);
  EXPECT_EQ(t.stimulus_path, expected.stimulus_path);
  EXPECT_EQ(t.stimulus_sha256, expected.stimulus_sha256);
  EXPECT_EQ(t.roi_mask_path, expected.roi_mask_path);
  EXPECT_EQ(t.roi_mask_sha256, expected.roi_mask_sha256);
  EXPECT_EQ(t.placement.x_px, 128.0);
  EXPECT_EQ(t.placement.y_px, 102.5);
  EXPECT_EQ(t.placement.width_px, 1024.0);
  EXPECT_EQ(t.placement.height_px, 819.0);
  EXPECT_EQ(t.onset_device_us, 8'000'000);
  EXPECT_EQ(t.offset_device_us, std::optional<TimeUs>(9'000'000));
  EXPECT_EQ(t.attempt, 1);
  EXPECT_EQ(t.status, TrialStatus::complete);
  EXPECT_TRUE(attempts[0].filler);
  EXPECT_EQ(attempts[0].region, "");
  // The interrupted attempt is kept, flagged incomplete, without an offset.
  EXPECT_EQ(attempts[1].id, written.trial_rerun_first);
  EXPECT_EQ(attempts[1].status, TrialStatus::incomplete);
  EXPECT_FALSE(attempts[1].offset_device_us.has_value());
  EXPECT_EQ(attempts[2].attempt, 2);
  EXPECT_EQ(attempts[2].dropped_frames, 2);
}

TEST_F(StoreRoundTrip, CompleteTrialsGiveOneRecordPerPositionNeverMixingAttempts) {
  const StoreReader reader(path);
  const auto trials = reader.complete_trials();
  ASSERT_EQ(trials.size(), 3u);
  EXPECT_EQ(trials[0].position, 1);
  EXPECT_EQ(trials[1].position, 2);
  EXPECT_EQ(trials[1].id, written.trial_rerun_second);
  EXPECT_EQ(trials[2].position, 3);
  // The second attempt's samples are exactly its own 1 s window: 60 samples.
  const GazeTrace trace = reader.trial_samples(trials[1]);
  ASSERT_EQ(trace.size(), 60u);
  EXPECT_GE(trace.time_us.front(), 6'000'000);
  EXPECT_LT(trace.time_us.back(), 7'000'000);
  EXPECT_EQ(reader.first_unfinished_position("S01"), std::nullopt);
}

TEST_F(StoreRoundTrip, SamplesRoundTripWithNaNAndFlags) {
  const StoreReader reader(path);
  EXPECT_EQ(reader.sample_count(written.session_s01), 600);
  const auto raw = reader.raw_samples(written.session_s01);
  ASSERT_EQ(raw.size(), 600u);
  for (std::int64_t i = 0; i < 600; ++i) {
    const GazeSample e = make_sample(i);
    const GazeSample& a = raw[static_cast<std::size_t>(i)];
    ASSERT_EQ(a.index, e.index);
    ASSERT_EQ(a.device_time_us, e.device_time_us);
    ASSERT_EQ(a.host_time_us, e.host_time_us);
    expect_same(e.raw_x, a.raw_x, "raw_x");
    expect_same(e.raw_y, a.raw_y, "raw_y");
    expect_same(e.x_px, a.x_px, "x_px");
    expect_same(e.y_px, a.y_px, "y_px");
    expect_same(e.pupil, a.pupil, "pupil");
    expect_same(e.confidence, a.confidence, "confidence");
    ASSERT_EQ(a.flags, e.flags);
  }
}

TEST_F(StoreRoundTrip, SamplesByDeviceTimeRangeAreHalfOpen) {
  const StoreReader reader(path);
  // Samples are at i * 16667 us: [16667 * 10, 16667 * 20) holds i = 10..19.
  const GazeTrace trace = reader.samples(written.session_s01, 166'670, 333'340);
  ASSERT_EQ(trace.size(), 10u);
  EXPECT_EQ(trace.time_us[0], 166'670);
  EXPECT_EQ(trace.time_us[9], 19 * 16667);
  // i = 10 is valid, i = 10 % 7 == 3 is track loss.
  EXPECT_EQ(trace.valid[0], 0);
  EXPECT_TRUE(std::isnan(trace.x_px[0]));
  EXPECT_EQ(trace.valid[1], 1);
  EXPECT_EQ(trace.x_px[1], make_sample(11).x_px);
  EXPECT_EQ(trace.pupil[1], make_sample(11).pupil);
}

TEST_F(StoreRoundTrip, MessagesKeepTextTimesAndTrial) {
  const StoreReader reader(path);
  const auto all = reader.messages(written.session_s01);
  ASSERT_EQ(all.size(), 4u);
  EXPECT_EQ(all[0].message.text, "stimulus_onset filler-1");
  EXPECT_EQ(all[0].message.device_time_us, 1'000'000);
  EXPECT_EQ(all[0].message.host_time_us, 6'000'000);
  EXPECT_EQ(all[2].message.text, "stimulus_onset golfball-2\tagain");
  EXPECT_EQ(all[2].trial_id, std::optional<std::int64_t>(written.trial_rerun_second));
  EXPECT_FALSE(all[3].trial_id.has_value());
  const auto of_trial = reader.messages(written.session_s01, written.trial_rerun_first);
  ASSERT_EQ(of_trial.size(), 1u);
  EXPECT_EQ(of_trial[0].message.device_time_us, 3'000'000);
}

TEST_F(StoreRoundTrip, IntegrityCheckIsOk) {
  const StoreReader reader(path, IntegrityCheck::full);
  EXPECT_EQ(reader.integrity_check(), "ok");
}

}  // namespace
}  // namespace persuade::store

namespace persuade::store {
namespace {

TEST(StoreConcurrency, AReaderSeesCommittedSamplesWhileTheWriterRecords) {
  persuade::testing::TempDir dir;
  const auto path = dir / "live.persuade";
  auto store = RecordingStore::create(path, testing::make_study());
  store->add_subject(testing::make_subject("S01", 0));
  SessionRecord s;
  s.subject_code = "S01";
  const auto session = store->begin_session(s);
  for (std::int64_t i = 0; i < 120; ++i) store->record_sample(session, testing::make_sample(i));
  store->flush();
  const StoreReader reader(path);
  EXPECT_EQ(reader.sample_count(session), 120);
  for (std::int64_t i = 120; i < 240; ++i) store->record_sample(session, testing::make_sample(i));
  store->flush();
  EXPECT_EQ(reader.sample_count(session), 240);
  // Closing with a reader attached leaves the file in WAL mode; the reader
  // keeps reading and a later reader opens it.
  store->close();
  EXPECT_EQ(reader.sample_count(session), 240);
  EXPECT_EQ(StoreReader(path, IntegrityCheck::full).sample_count(session), 240);
}

}  // namespace
}  // namespace persuade::store
