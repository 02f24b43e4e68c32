#include "persuade/protocols/session.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <deque>
#include <numeric>
#include <random>
#include <set>

#include "persuade/core/error.hpp"
#include "persuade/store/recording_store.hpp"
#include "persuade/store/store_reader.hpp"
#include "persuade/core/version.hpp"
#include "persuade/protocols/orders.hpp"
#include "persuade/protocols/stimuli.hpp"
#include "persuade/stimulus/gaze_monitor.hpp"
#include "persuade/stimulus/presenter.hpp"
#include "persuade/tracker/calibration.hpp"
#include "persuade/tracker/recorder.hpp"
#include "persuade/tracker/sim.hpp"
#include "persuade/tracker/tracker.hpp"

namespace persuade::protocols {
namespace fs = std::filesystem;

namespace {

// ---------------------------------------------------------------------------

struct StoppedBySubject {};  // Escape / window closed / test abort

store::StudyInfo study_info(const Protocol& p) {
  store::StudyInfo info;
  info.name = p.name;
  info.protocol_hash = p.sha256;
  info.protocol_version = std::to_string(p.version);
  info.program_version = std::string(version());
  info.seeds["order"] = p.ordering.seed;
  info.display = p.display;
  info.protocol_text = p.text;  // the store describes its own study
  return info;
}

// The first order slot that no included subject holds.
int free_order_slot(const store::StoreReader& reader) {
  std::vector<std::int64_t> taken;
  for (const auto& s : reader.subjects()) {
    if (s.status == store::SubjectStatus::included) taken.push_back(s.order_index);
  }
  int slot = 0;
  while (std::find(taken.begin(), taken.end(), slot) != taken.end()) ++slot;
  return slot;
}

class Runner final : public stimulus::PresenterSink, private tracker::SampleSink {
 public:
  Runner(const Protocol& p, const SessionOptions& o) : p_(p), o_(o) {}

  SessionOutcome run();

  void on_event(const stimulus::PresenterEvent& e) override {
    const TimeUs device = to_device(e.time_us);
    Message m = e.to_message();
    m.device_time_us = device;
    m.host_time_us = e.time_us;
    if (store_ && session_id_) store_->record_message(session_id_, m, trial_id_);
    if (e.kind == stimulus::PresenterEventKind::aborted) aborted_ = true;
  }

  // The building-block screens (show_image, show_blank) report no onset
  // events of their own: the first flip showing the new screen is the onset.
  void on_frame(const stimulus::FrameRecord& f) override {
    if (awaiting_ == stimulus::Screen::stimulus && f.screen == stimulus::Screen::stimulus) {
      onset_device_ = to_device(f.flip_us);
      awaiting_ = stimulus::Screen::target;  // nothing awaited
      frame_message("stimulus_onset", f);
    } else if (awaiting_ == stimulus::Screen::blank && f.screen == stimulus::Screen::blank) {
      offset_device_ = to_device(f.flip_us);
      awaiting_ = stimulus::Screen::target;
      frame_message("stimulus_offset", f);
    }
  }

 private:
  // Host (presenter clock) -> device time through the latest samples: the
  // smallest host - device difference seen recently is the arrival offset
  // with the least transport delay.
  TimeUs to_device(TimeUs host) const {
    const auto offset = recorder_ ? recorder_->tally().host_minus_device_us : std::nullopt;
    return offset ? host - *offset : host;
  }
  bool any_sample() const { return recorder_ && recorder_->tally().samples > 0; }
  TimeUs last_device() const { return recorder_->tally().last_device_us; }

  // tracker::SampleSink: every pulled batch, calibrated once a map is set.
  void on_samples(std::span<const tracker::TrackerSample> got) override {
    for (const auto& s : got) {
      store_->record_sample(session_id_, s.gaze);
      recent_.push_back(s.gaze);
      if (monitor_) monitor_->add_gaze(s.gaze);
    }
    while (!recent_.empty() && recent_.front().device_time_us < last_device() - 200'000)
      recent_.pop_front();
    if (calibration_) calibration_->add_samples(got);
  }
  void on_message(const Message& m) override {
    store_->record_message(session_id_, m, trial_id_);
    if (calibration_) calibration_->add_message(m);  // a tracker-paced calibration's events
  }
  TimeUs device_now() const { return to_device(clock_->now_us()); }

  void open_store();
  void assign_subject();
  void open_devices();
  void await_first_sample();
  void pump();
  void frame(bool* clicked);
  void note(const std::string& line) {
    if (o_.observer) o_.observer->on_note(line);
  }
  SessionStatus current_status() const;
  void status(SessionPhase phase, int trial);
  void refresh_monitor_status();
  bool calibrate();
  bool drift_check(int position);
  void run_trial(const Trial& t);
  void message(const std::string& text);
  void frame_message(const std::string& what, const stimulus::FrameRecord& f) {
    Message m;
    m.device_time_us = to_device(f.flip_us);
    m.host_time_us = f.flip_us;
    m.text = what + " position=" + std::to_string(current_position_) +
             " frame=" + std::to_string(f.frame);
    store_->record_message(session_id_, m, trial_id_);
  }
  stimulus::Screen awaiting_ = stimulus::Screen::target;  // target = nothing awaited
  int current_position_ = 0;

  const Protocol& p_;
  const SessionOptions& o_;
  SteadyClock steady_;
  Clock* clock_ = nullptr;
  StimulusManifest manifest_;
  std::unique_ptr<store::RecordingStore> store_;
  std::unique_ptr<tracker::Tracker> owned_tracker_;
  tracker::Tracker* tracker_ = nullptr;  // owned_tracker_ or SessionOptions::tracker
  std::unique_ptr<stimulus::GazeMonitor> monitor_;  // before presenter_: outlives it
  std::unique_ptr<stimulus::Presenter> presenter_;
  stimulus::PresenterConfig presenter_config_;  // what presenter_ was opened with
  std::unique_ptr<tracker::Recorder> recorder_;  // pull -> calibrate -> on_samples
  tracker::CalibrationSession* calibration_ = nullptr;  // while calibrating
  SessionOutcome out_;
  SubjectOrder order_;
  std::int64_t session_id_ = 0;
  std::optional<std::int64_t> trial_id_;
  std::deque<GazeSample> recent_;  // calibrated samples of the last 200 ms
  std::string tracker_uri_;
  TimeUs onset_device_ = 0, offset_device_ = 0;
  bool aborted_ = false;
  std::string last_validation_;
  SessionPhase phase_ = SessionPhase::starting;  // of the last status()
  int phase_trial_ = 0;
  TimeUs monitor_status_us_ = 0;
};

void Runner::open_store() {
  const fs::path stimuli = o_.stimuli.empty() ? p_.resolve(p_.stimulus_dir) : o_.stimuli;
  manifest_ = read_manifest(stimuli);
  if (manifest_.protocol_sha256 != p_.sha256) {
    throw InputError(
        SourceLocation{(stimuli / "manifest.json").string(), {}, {}},
        "stimuli were built from another version of the protocol: run 'persuade protocol build " +
            p_.file.string() + "'");
  }
  if (const auto stale = stale_files(manifest_); !stale.empty()) {
    throw InputError(SourceLocation{(stimuli / "manifest.json").string(), {}, {}},
                     "stimulus files changed since they were built (" + stale.front() +
                         "): run 'persuade protocol build'");
  }
  const fs::path path = o_.store.empty() ? p_.resolve(p_.store) : o_.store;
  store_ = store::RecordingStore::open_or_create(path, study_info(p_));
}

void Runner::assign_subject() {
  const store::StoreReader reader(store_->path());
  const auto existing = reader.subject(o_.subject);
  if (!o_.resume && existing) {
    throw InputError(
        SourceLocation{store_->path().string(), {}, {}},
        "subject '" + o_.subject + "' already exists (use --resume to continue their session)");
  }
  if (o_.resume && !existing) {
    throw InputError(SourceLocation{store_->path().string(), {}, {}},
                     "subject '" + o_.subject + "' has no session to resume");
  }
  if (existing && existing->status == store::SubjectStatus::excluded) {
    throw InputError(SourceLocation{store_->path().string(), {}, {}},
                     "subject '" + o_.subject + "' was excluded: " + existing->exclusion_reason);
  }
  int slot = 0;
  if (existing) {
    slot = static_cast<int>(existing->order_index);
    // The first position without a complete (or excluded) attempt; positions
    // never begun are not in the store, so count up from 1.
    std::set<int> done;
    for (const auto& t : reader.trial_attempts(o_.subject)) {
      if (t.status != store::TrialStatus::incomplete) done.insert(t.position);
    }
    out_.first_position = 1;
    while (done.count(out_.first_position)) ++out_.first_position;
  } else {
    slot = free_order_slot(reader);
    store::SubjectRecord subject;
    subject.code = o_.subject;
    subject.order_index = slot;
    store_->add_subject(subject);
    out_.first_position = 1;
  }
  // Orders are prefix-stable: slot k's order depends only on slots < k.
  const int period = balance_period(p_);
  const int count = ((slot + 1 + period - 1) / period) * period;
  order_ = generate_orders(p_, count, p_.ordering.seed).subjects[static_cast<std::size_t>(slot)];
  out_.order_slot = slot;
}

void Runner::open_devices() {
  clock_ = o_.clock ? o_.clock : &steady_;
  tracker::TrackerOptions topts;
  topts.clock = clock_;
  if (o_.virtual_subject) topts.sim_gaze = o_.virtual_subject->gaze();
  const std::string uri = o_.tracker_uri.empty() ? p_.tracker_uri : o_.tracker_uri;
  tracker_uri_ = uri;
  if (o_.tracker) {
    tracker_ = o_.tracker;
  } else {
    owned_tracker_ = tracker::open_tracker(uri, topts);
    tracker_ = owned_tracker_.get();
  }
  stimulus::PresenterConfig pc;
  pc.width_px = p_.display.width_px;
  pc.height_px = p_.display.height_px;
  pc.fullscreen = o_.fullscreen;
  pc.fallback_refresh_hz = p_.display.refresh_hz;
  pc.frames_log = o_.frames_log;
  pc.redraw_only_on_change = o_.redraw_only_on_change;
  // Pupil Capture finds the screen by the surface markers at its corners.
  pc.surface_markers = uri.rfind("pupil:", 0) == 0;
  // Fast mode moves the clock in the presenter's deadline sleeps: never vsync.
  if (o_.redraw_only_on_change) pc.allow_vsync = false;
  presenter_config_ = pc;
  presenter_ = stimulus::open_presenter(
      o_.headless ? stimulus::PresenterBackend::headless : stimulus::PresenterBackend::window, pc,
      *clock_, this);
  if (o_.monitor) {
    monitor_ = std::make_unique<stimulus::GazeMonitor>(stimulus::MonitorConfig{}, pc);
    presenter_->attach_monitor(monitor_.get());
  }
  // Started before the session record: a network tracker learns its rate
  // from the device in its handshake.
  tracker_->start();
  store::SessionRecord session;
  session.subject_code = o_.subject;
  session.tracker_uri = uri;
  session.sampling_rate_hz = tracker_->capabilities().nominal_rate_hz;
  session_id_ = store_->begin_session(session);
  out_.session_id = session_id_;
  recorder_ = std::make_unique<tracker::Recorder>(*tracker_);
}

// Device time comes from the samples (to_device): until the first one has
// arrived the runner has only the host clock, so nothing is shown, stamped
// or announced to a virtual subject before it (a real-time virtual subject
// told of a target at host time would wait for it for hours of device time).
// A tracker delivers within a period or two of its start; lock step delivers
// record 0 at the start itself.
void Runner::await_first_sample() {
  constexpr TimeUs kTimeoutUs = 5'000'000;
  const TimeUs started = clock_->now_us();
  while (!any_sample()) {
    frame(nullptr);
    if (!any_sample() && clock_->now_us() - started > kTimeoutUs) {
      throw RunError("tracker " + tracker_uri_ + ": no sample within " +
                     std::to_string(kTimeoutUs / 1'000'000) + " s of starting");
    }
  }
}

void Runner::pump() {
  recorder_->drain(*this);
  out_.samples = recorder_->tally().samples;
}

// One presenter frame, then the samples that arrived during it.
void Runner::frame(bool* clicked) {
  const auto click = presenter_->step();
  pump();
  if (presenter_->aborted() || aborted_) throw StoppedBySubject{};
  refresh_monitor_status();
  if (clicked) {
    *clicked =
        click.has_value() || (o_.virtual_subject && o_.virtual_subject->clicks_at(device_now()));
  }
}

SessionStatus Runner::current_status() const {
  SessionStatus s;
  s.subject = o_.subject;
  s.phase = phase_;
  s.trial = phase_trial_;
  s.trials = static_cast<int>(order_.trials.size());
  const tracker::RecorderTally& tally = recorder_->tally();
  s.tracker_rate_hz = tally.rate_hz();
  s.dropped_records = tracker_->stats().dropped_records();
  s.track_loss_pct = tally.samples ? 100.0 * static_cast<double>(tally.track_lost) /
                                         static_cast<double>(tally.samples)
                                   : 0;
  s.last_validation = last_validation_;
  return s;
}

void Runner::status(SessionPhase phase, int trial) {
  phase_ = phase;
  phase_trial_ = trial;
  if (!o_.observer && !monitor_) return;
  const SessionStatus s = current_status();
  if (o_.observer) o_.observer->on_status(s);
  if (monitor_) monitor_->set_status(format_status(s));
}

// The monitor's title between phase changes: rate and loss twice a second.
void Runner::refresh_monitor_status() {
  if (!monitor_) return;
  const TimeUs now = clock_->now_us();
  if (now - monitor_status_us_ < 500'000) return;
  monitor_status_us_ = now;
  monitor_->set_status(format_status(current_status()));
}

void Runner::message(const std::string& text) {
  Message m;
  m.device_time_us = device_now();
  m.host_time_us = clock_->now_us();
  m.text = text;
  store_->record_message(session_id_, m, trial_id_);
}

store::CalibrationRecord calibration_record(const tracker::CalibrationResult& r,
                                            std::int64_t session, TimeUs when) {
  store::CalibrationRecord c;
  c.session_id = session;
  c.device_time_us = when;
  c.model = "quadratic";
  if (r.fit) c.map_json = r.fit->to_json();
  for (const auto& d : r.dense) {
    store::CalibrationPoint pt;
    pt.target_x_px = d.target.x_px;
    pt.target_y_px = d.target.y_px;
    pt.raw_x = d.raw_mean.x;
    pt.raw_y = d.raw_mean.y;
    pt.fitted_x_px = d.fitted.x_px;
    pt.fitted_y_px = d.fitted.y_px;
    pt.residual_px = d.residual_px;
    pt.samples_used = d.samples_used;
    c.points.push_back(pt);
  }
  c.mean_residual_px = r.mean_residual_px;
  c.max_residual_px = r.max_residual_px;
  return c;
}

store::ValidationRecord validation_record(const tracker::CalibrationResult& r, std::int64_t session,
                                          std::int64_t calibration, TimeUs when, double threshold) {
  store::ValidationRecord v;
  v.session_id = session;
  v.calibration_id = calibration;
  v.device_time_us = when;
  v.threshold_px = threshold;
  v.passed = r.accepted;
  for (const auto& q : r.validation) {
    store::ValidationPoint pt;
    pt.point_index = q.index;
    pt.attempt = q.redos + 1;
    pt.target_x_px = q.target.x_px;
    pt.target_y_px = q.target.y_px;
    pt.accuracy_px = q.accuracy_px;
    pt.accuracy_deg = q.accuracy_deg;
    pt.precision_rms_s2s_px = q.rms_s2s_px;
    pt.precision_rms_s2s_deg = q.rms_s2s_deg;
    pt.precision_sd_px = q.sd_px;
    pt.precision_sd_deg = q.sd_deg;
    pt.precision_bcea_px2 = q.bcea_px2;
    pt.precision_bcea_deg2 = q.bcea_deg2;
    pt.data_loss = q.data_loss;
    pt.passed = q.passed;
    v.points.push_back(pt);
  }
  return v;
}

// Calibration + validation through the presenter; false when the subject is
// excluded.
bool Runner::calibrate() {
  tracker::CalibrationConfig cfg;
  cfg.display = p_.display;
  cfg.validation_count = p_.calibration.validation_points;
  cfg.validation_seed = p_.ordering.seed * 1000003ULL +
                        static_cast<std::uint64_t>(out_.order_slot) +
                        static_cast<std::uint64_t>(out_.recalibrations) * 7919ULL;
  cfg.accept_px = p_.calibration.max_error_px;
  cfg.rate_hz = tracker_->capabilities().nominal_rate_hz;
  cfg.max_point_redos = p_.calibration.max_point_redos;
  cfg.max_attempts = p_.calibration.max_attempts;
  cfg.send_tracker_commands = tracker_->capabilities().accepts_calibration_commands;
  if (p_.calibration.tracker_points == 0) cfg.tracker_points = {};
  tracker::CalibrationSession session(cfg, tracker_);
  calibration_ = &session;
  recorder_->set_calibration(std::nullopt);  // calibrate on raw tracker space
  presenter_->set_cursor_visible(true);
  message("calibration_start");
  session.begin(device_now());
  std::uint64_t shown = ~0ULL;
  while (!session.status().finished()) {
    const auto st = session.status();
    if (st.target_serial != shown) {
      shown = st.target_serial;
      presenter_->show_target(st.target.x_px, st.target.y_px);
      if (o_.virtual_subject)
        o_.virtual_subject->on_target({st.target.x_px, st.target.y_px}, device_now());
      status(SessionPhase::calibration, 0);
    }
    bool clicked = false;
    frame(&clicked);
    if (clicked) session.click(device_now());
  }
  calibration_ = nullptr;
  presenter_->set_cursor_visible(false);
  const auto& result = session.result();
  const TimeUs now = device_now();
  const std::int64_t cal_id = store_->add_calibration(calibration_record(result, session_id_, now));
  store_->add_validation(validation_record(result, session_id_, cal_id, now, cfg.accept_px));
  char line[160];
  std::snprintf(line, sizeof line, "%s: mean %.1f px, max %.1f px",
                result.accepted ? "passed" : "failed", result.mean_accuracy_px,
                result.max_accuracy_px);
  last_validation_ = line;
  message(std::string("validation ") + line);
  if (!result.accepted) {
    store_->set_subject_status(o_.subject, store::SubjectStatus::excluded, result.exclusion_reason);
    out_.excluded = true;
    out_.exclusion_reason = result.exclusion_reason;
    note("subject " + o_.subject + " excluded: " + result.exclusion_reason);
    return false;
  }
  recorder_->set_calibration(result.fit);
  return true;
}

// Waits for a click with the gaze on the cross; recalibrates after repeated
// failures. False when a recalibration excluded the subject.
bool Runner::drift_check(int position) {
  const double cx = p_.display.width_px / 2.0, cy = p_.display.height_px / 2.0;
  int failures = 0;
  for (;;) {
    presenter_->show_fixation();
    if (o_.virtual_subject) o_.virtual_subject->on_fixation_cross({cx, cy}, device_now());
    status(SessionPhase::drift_check, position);
    const TimeUs shown_at = device_now();
    bool clicked = false;
    while (!clicked) {
      frame(&clicked);
      if (clicked &&
          device_now() - shown_at < static_cast<TimeUs>(p_.timing.fixation_min_ms * 1000))
        clicked = false;
    }
    // Gaze over the last 100 ms before the click.
    double sx = 0, sy = 0;
    int n = 0;
    for (const auto& s : recent_) {
      if (s.device_time_us < last_device() - 100'000 || !s.valid()) continue;
      sx += s.x_px;
      sy += s.y_px;
      ++n;
    }
    const double distance = n ? std::hypot(sx / n - cx, sy / n - cy) : INFINITY;
    if (distance <= p_.timing.drift_tolerance_px) {
      char line[96];
      std::snprintf(line, sizeof line, "drift_check_passed position=%d distance_px=%.1f", position,
                    distance);
      message(line);
      return true;
    }
    ++failures;
    ++out_.drift_failures;
    char line[96];
    std::snprintf(line, sizeof line, "drift_check_failed position=%d distance_px=%.1f", position,
                  distance);
    message(line);
    if (failures >= p_.timing.drift_failures_before_recalibration) {
      ++out_.recalibrations;
      message("recalibration position=" + std::to_string(position));
      note("drift check failed " + std::to_string(failures) + " times: recalibrating");
      if (!calibrate()) return false;
      failures = 0;
    }
  }
}

void Runner::run_trial(const Trial& t) {
  const StimulusImage* img = manifest_.find(t.image.key());
  if (!img) {
    throw InputError(
        SourceLocation{(manifest_.directory / "manifest.json").string(), {}, {}},
        "no stimulus for image '" + t.image.key() + "': run 'persuade protocol build'");
  }
  const auto picture = stimulus::read_png(manifest_.path_of(img->file), 3);
  store::TrialRecord rec;
  rec.subject_code = o_.subject;
  rec.session_id = session_id_;
  rec.position = t.position;
  rec.image_set = t.image.is_filler() ? "filler" : t.image.image_set;
  rec.method = t.image.method;
  rec.region = t.analysis_region;
  rec.filler = t.image.is_filler();
  rec.image = t.image.key();
  rec.stimulus_path = img->file;
  rec.stimulus_sha256 = img->sha256;
  if (!rec.filler) {
    const auto mask = img->masks.find(t.analysis_region);
    if (mask != img->masks.end()) {
      rec.roi_mask_path = mask->second.file;
      rec.roi_mask_sha256 = mask->second.sha256;
    }
  }
  // Where the presenter draws it (scaled down to clear Pupil's markers).
  rec.placement = stimulus::stimulus_rect(presenter_config_, picture.width, picture.height);
  // The monitor outlines the analysis region (read now, not after the onset).
  stimulus::Image roi;
  if (monitor_ && !rec.roi_mask_path.empty())
    roi = stimulus::read_png(manifest_.path_of(rec.roi_mask_path), 1);
  // The record exists before the stimulus appears, so an attempt killed
  // mid-trial is kept (incomplete); its onset is filled in on completion.
  rec.onset_device_us = device_now();
  rec.attempt = 0;  // the next free attempt number of this position
  trial_id_ = store_->begin_trial(rec);
  onset_device_ = offset_device_ = 0;
  current_position_ = t.position;
  const int dropped_before = presenter_->total_dropped_frames();
  awaiting_ = stimulus::Screen::stimulus;
  presenter_->show_image(picture);
  if (!roi.empty()) monitor_->set_regions(roi);
  status(SessionPhase::trial, t.position);
  bool announced = false;
  TimeUs onset = 0;
  for (;;) {
    frame(nullptr);
    if (onset_device_ && !announced) {
      announced = true;
      onset = onset_device_;
      if (o_.virtual_subject) {
        o_.virtual_subject->on_stimulus(manifest_.path_of(img->file), rec.placement, onset);
      }
      if (o_.abort_after_onset_of == t.position) throw StoppedBySubject{};
    }
    if (announced && device_now() - onset >= static_cast<TimeUs>(p_.timing.stimulus_ms * 1000))
      break;
  }
  awaiting_ = stimulus::Screen::blank;
  presenter_->show_blank();
  if (o_.virtual_subject) o_.virtual_subject->on_blank(device_now());
  const TimeUs blank_start = device_now();
  while (offset_device_ == 0 ||
         device_now() - blank_start < static_cast<TimeUs>(p_.timing.blank_ms * 1000)) {
    frame(nullptr);
  }
  store_->finish_trial(*trial_id_, offset_device_, store::TrialStatus::complete,
                       presenter_->total_dropped_frames() - dropped_before, onset);
  trial_id_.reset();
  ++out_.trials_completed;
}

SessionOutcome Runner::run() {
  out_.subject = o_.subject;
  open_store();
  assign_subject();
  if (out_.first_position > static_cast<int>(order_.trials.size())) {
    note("subject " + o_.subject + " has completed every trial");
    return out_;
  }
  open_devices();
  try {
    await_first_sample();
    message("session_start subject=" + o_.subject + " order_slot=" +
            std::to_string(out_.order_slot) + " first_position=" +
            std::to_string(out_.first_position) + (o_.resume ? " resumed" : ""));
    if (calibrate()) {
      for (const auto& t : order_.trials) {
        if (t.position < out_.first_position) continue;
        if (!drift_check(t.position)) break;
        run_trial(t);
      }
    }
    status(out_.excluded ? SessionPhase::excluded : SessionPhase::done,
           static_cast<int>(order_.trials.size()));
  } catch (const StoppedBySubject&) {
    out_.aborted = true;
    message("session_aborted");
  }
  tracker_->stop();
  pump();
  presenter_->finish();
  if (monitor_) out_.monitor_frames = monitor_->frames_drawn();
  store_->end_session(session_id_);
  store_->close();
  return out_;
}

}  // namespace

std::string_view to_string(SessionPhase phase) {
  switch (phase) {
    case SessionPhase::starting:
      return "starting";
    case SessionPhase::calibration:
      return "calibration";
    case SessionPhase::drift_check:
      return "drift check";
    case SessionPhase::trial:
      return "trial";
    case SessionPhase::done:
      return "done";
    case SessionPhase::excluded:
      return "excluded";
  }
  return "starting";
}

std::string format_status(const SessionStatus& s) {
  char line[256];
  std::snprintf(line, sizeof line,
                "%s | %s %d/%d | %.1f Hz | dropped %lld | lost %.1f %% | validation %s",
                s.subject.c_str(), std::string(to_string(s.phase)).c_str(), s.trial, s.trials,
                s.tracker_rate_hz,
                static_cast<long long>(s.dropped_records), s.track_loss_pct,
                s.last_validation.empty() ? "-" : s.last_validation.c_str());
  return line;
}

SessionOutcome run_session(const Protocol& protocol, const SessionOptions& options) {
  if (options.subject.empty()) throw InputError("--subject: a subject code is required");
  if (options.headless && options.virtual_subject == nullptr) {
    throw InputError(
        "--presenter headless: a headless presenter has no input device; it needs "
        "--virtual-subject");
  }
  Runner runner(protocol, options);
  return runner.run();
}

}  // namespace persuade::protocols
