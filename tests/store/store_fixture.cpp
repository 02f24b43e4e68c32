#include "store_fixture.hpp"

#include <cmath>

namespace persuade::store::testing {

StudyInfo make_study() {
  StudyInfo s;
  s.name = "kim-varshney-2008";
  s.protocol_hash = "3f2a9c0d5e6b7a8f9e0d1c2b3a4f5e6d7c8b9a0f1e2d3c4b5a6f7e8d9c0b1a2f";
  s.protocol_version = "1.0";
  s.program_version = "0.1.0";
  s.seeds = {{"order", 20080101u}, {"validation", 18446744073709551615u}};
  s.created_unix_s = 1765677600;
  s.display = DisplayGeometry::paper_default();
  s.protocol_text = "[study]\nname = \"kim-varshney-2008\"\n";
  return s;
}

SubjectRecord make_subject(const std::string& code, std::int64_t order_index) {
  SubjectRecord r;
  r.code = code;
  r.order_index = order_index;
  r.created_unix_s = 1765677700 + order_index;
  return r;
}

CalibrationRecord make_calibration(std::int64_t session_id, TimeUs t_us) {
  CalibrationRecord c;
  c.session_id = session_id;
  c.device_time_us = t_us;
  c.model = "poly2";
  // The store keeps the map's JSON as written (it does not parse it).
  c.map_json = R"({"type":"quadratic","centre":[320.5,240.25],"scale":1e3,"cx":[1,2,3,4,5,6]})";
  c.coefficients_x = {1.5, 2.25, -0.125, 1e-6, 3.0e-9, 0.1};
  c.coefficients_y = {-4.0, 0.5, 2.0, kNaN, 7.0, 1.0 / 3.0};
  for (int i = 0; i < 13; ++i) {
    CalibrationPoint p;
    p.target_x_px = 100.0 + 90.0 * (i % 5);
    p.target_y_px = 80.0 + 200.0 * (i / 5);
    p.raw_x = 0.1 * i;
    p.raw_y = 0.2 * i;
    p.fitted_x_px = p.target_x_px + 0.5;
    p.fitted_y_px = p.target_y_px - 0.25;
    p.residual_px = std::hypot(0.5, 0.25);
    p.samples_used = 30 + i;
    c.points.push_back(p);
  }
  c.mean_residual_px = std::hypot(0.5, 0.25);
  c.max_residual_px = 1.75;
  return c;
}

ValidationRecord make_validation(std::int64_t session_id, std::int64_t calibration_id,
                                 TimeUs t_us) {
  ValidationRecord v;
  v.session_id = session_id;
  v.calibration_id = calibration_id;
  v.device_time_us = t_us;
  v.threshold_px = 30;
  v.passed = true;
  for (int i = 0; i < 16; ++i) {
    ValidationPoint p;
    p.point_index = i;
    p.target_x_px = 50.0 + 70.0 * i;
    p.target_y_px = 900.0 - 50.0 * i;
    p.accuracy_px = 10.0 + i;
    p.accuracy_deg = 0.25 + 0.01 * i;
    p.precision_rms_s2s_px = 1.5;
    p.precision_rms_s2s_deg = 0.04;
    p.precision_sd_px = 2.5;
    p.precision_sd_deg = 0.06;
    p.precision_bcea_px2 = 9.5;
    p.precision_bcea_deg2 = 0.012;
    p.data_loss = 0.0625;
    p.passed = true;
    v.points.push_back(p);
  }
  // Point 3 failed once and was redone.
  v.points[3].passed = false;
  v.points[3].accuracy_px = 41.0;
  ValidationPoint redo = v.points[3];
  redo.attempt = 2;
  redo.passed = true;
  redo.accuracy_px = 12.0;
  v.points.push_back(redo);
  return v;
}

TrialRecord make_trial(const std::string& subject, std::int64_t session_id, int position,
                       TimeUs onset_us) {
  TrialRecord t;
  t.subject_code = subject;
  t.session_id = session_id;
  t.position = position;
  t.image_set = position == 1 ? "filler" : "golfball";
  t.filler = position == 1;
  t.method = position == 3 ? Method::persuasion : Method::original;
  t.region = t.filler ? "" : "left";
  t.image = t.filler ? "filler-1" : "golfball-" + std::to_string(position);
  t.stimulus_path = "stimuli/" + t.image + ".png";
  t.stimulus_sha256 = std::string(64, static_cast<char>('a' + position));
  t.roi_mask_path = t.filler ? "" : "stimuli/" + t.image + "-left-mask.png";
  t.roi_mask_sha256 = t.filler ? "" : std::string(64, '0' + static_cast<char>(position));
  t.placement = ScreenRect{128.0, 102.5, 1024.0, 819.0};
  t.onset_device_us = onset_us;
  return t;
}

GazeSample make_sample(std::int64_t i) {
  GazeSample s;
  s.index = i;
  s.device_time_us = i * 16667;
  s.host_time_us = 5'000'000 + i * 16667 + (i % 3) * 211;
  const bool lost = i % 7 == 3;
  s.raw_x = lost ? 0.0 : 100.0 + 0.25 * static_cast<double>(i);
  s.raw_y = lost ? 0.0 : 200.0 - 0.125 * static_cast<double>(i);
  s.x_px = lost ? kNaN : 640.0 + std::sin(0.01 * static_cast<double>(i)) * 300.0;
  s.y_px = lost ? kNaN : 512.0 + std::cos(0.01 * static_cast<double>(i)) * 200.0;
  s.pupil = lost ? kNaN : 1200.0 + static_cast<double>(i % 50);
  // A confidence as Pupil Core reports one (also with lost samples), none
  // on every fifth sample, as from a tracker that gives none.
  s.confidence = i % 5 == 4 ? kNaN : 0.25 + 0.005 * static_cast<double>(i % 150);
  s.flags = lost ? kSampleTrackLost : kSampleValid;
  return s;
}

PopulatedStore populate(RecordingStore& store, const std::string& tracker_uri) {
  PopulatedStore out;
  store.add_subject(make_subject("S01", 0));
  store.add_subject(make_subject("S02", 1));
  SessionRecord session;
  session.subject_code = "S01";
  session.tracker_uri = tracker_uri;
  session.started_unix_ms = 1765677800000;
  out.session_s01 = store.begin_session(session);
  session.subject_code = "S02";
  session.recorded_eye = "left";
  out.session_s02 = store.begin_session(session);

  const auto cal = store.add_calibration(make_calibration(out.session_s01, 100'000));
  store.add_validation(make_validation(out.session_s01, cal, 200'000));
  const auto cal2 = store.add_calibration(make_calibration(out.session_s02, 150'000));
  auto failed = make_validation(out.session_s02, cal2, 250'000);
  failed.passed = false;
  store.add_validation(failed);
  store.set_subject_status("S02", SubjectStatus::excluded, "validation failed 3 times");

  out.samples_per_session = 600;
  for (std::int64_t i = 0; i < out.samples_per_session; ++i) {
    store.record_sample(out.session_s01, make_sample(i));
    store.record_sample(out.session_s02, make_sample(i));
  }
  // S01: position 1 filler at 1 s, position 2 at 3 s (interrupted at 4 s,
  // re-run at 6 s), position 3 at 8 s.
  const auto t1 = store.begin_trial(make_trial("S01", out.session_s01, 1, 1'000'000));
  store.record_message(out.session_s01, Message{1'000'000, 6'000'000, "stimulus_onset filler-1"},
                       t1);
  store.finish_trial(t1, 2'000'000, TrialStatus::complete, 0);
  out.trial_rerun_first = store.begin_trial(make_trial("S01", out.session_s01, 2, 3'000'000));
  store.record_message(out.session_s01, Message{3'000'000, 8'000'000, "stimulus_onset golfball-2"},
                       out.trial_rerun_first);
  TrialRecord rerun = make_trial("S01", out.session_s01, 2, 6'000'000);
  rerun.attempt = 0;  // next free attempt
  out.trial_rerun_second = store.begin_trial(rerun);
  store.record_message(out.session_s01,
                       Message{6'000'000, 11'000'000, "stimulus_onset golfball-2\tagain"},
                       out.trial_rerun_second);
  store.finish_trial(out.trial_rerun_second, 7'000'000, TrialStatus::complete, 2);
  const auto t3 = store.begin_trial(make_trial("S01", out.session_s01, 3, 8'000'000));
  store.finish_trial(t3, 9'000'000, TrialStatus::complete, 0);
  store.record_message(out.session_s01, Message{9'500'000, 14'500'000, "session end, \"ok\""});
  store.end_session(out.session_s01);
  store.flush();
  return out;
}

PopulatedStore make_populated_store(const std::filesystem::path& path,
                                    const std::string& tracker_uri) {
  auto store = RecordingStore::create(path, make_study());
  PopulatedStore out = populate(*store, tracker_uri);
  store->close();
  return out;
}

}  // namespace persuade::store::testing
