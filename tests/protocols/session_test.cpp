// The session runner end to end: sim: tracker, the real presenter (headless:
// no X display; the window backend and the experimenter's monitor under a
// private Xvfb), a virtual subject, the store; a kill in trial 6 and --resume.
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <set>
#include <string_view>
#include <thread>

#include <nlohmann/json.hpp>

#include "persuade/analysis/trial_source.hpp"
#include "persuade/analysis/trials_table.hpp"
#include "persuade/core/error.hpp"
#include "persuade/store/store_reader.hpp"
#include "persuade/protocols/observer.hpp"
#include "persuade/protocols/session.hpp"
#include "persuade/tracker/calibration.hpp"
#include "persuade/tracker/tracker.hpp"
#include "persuade/protocols/stimuli.hpp"
#include "persuade/stimulus/presenter.hpp"
#include "small_study.hpp"
#include "test_support.hpp"
#include "x_display.hpp"

using namespace persuade;
using namespace persuade::protocols;
using persuade::testing::TempDir;

extern char** environ;

namespace {

// A tracker that starts and then never delivers anything.
class SilentTracker final : public tracker::Tracker {
 public:
  void start() override {}
  void stop() override {}
  std::size_t pull(std::span<tracker::TrackerSample>) override { return 0; }
  std::vector<Message> pull_messages() override { return {}; }
  void send_command(std::uint8_t) override {}
  tracker::Capabilities capabilities() const override { return {}; }
  tracker::TrackerStats stats() const override { return {}; }
};

class SessionTest : public ::testing::Test {
 protected:
  void SetUp() override {
    protocol_ = persuade::testing::write_small_study(dir_.path(), "session-test");
  }

  // Headless unless `window`; a window or the monitor needs an X display.
  SessionOutcome run(const std::string& subject, bool resume, int abort_after = 0,
                     const std::filesystem::path& store = {}, bool monitor = false,
                     bool window = false) {
    if (monitor || window) {
      EXPECT_TRUE(persuade::testing::ensure_x_display())
          << "no X display and Xvfb could not be started";
    }
    ManualClock clock(1'000'000);
    auto virtual_subject = make_rehearsal_observer(protocol_.display, 7);
    SessionOptions o;
    o.subject = subject;
    o.resume = resume;
    o.fullscreen = false;
    o.clock = &clock;
    o.virtual_subject = virtual_subject.get();
    o.abort_after_onset_of = abort_after;
    o.store = store;
    o.monitor = monitor;
    o.headless = !window;
    return run_session(protocol_, o);
  }

  /// `persuade run` of subject P01 with a virtual subject, in lock step.
  persuade::testing::CommandResult run_virtual_session(const std::string& tracker,
                                                       const std::string& store) {
    return persuade::testing::run_persuade({"run", (dir_ / "study.toml").string(), "--subject",
                                            "P01", "--tracker", tracker, "--store",
                                            (dir_ / store).string(), "--virtual-subject", "--fast",
                                            "--json"});
  }

  TempDir dir_;
  Protocol protocol_;
};

}  // namespace

TEST_F(SessionTest, AFullSessionRecordsThirteenCompleteTrials) {
  const auto out = run("S01", false);
  EXPECT_FALSE(out.excluded) << out.exclusion_reason;
  EXPECT_EQ(out.trials_completed, 13);
  const store::StoreReader reader(dir_ / "study.sqlite");
  const auto trials = reader.complete_trials();
  ASSERT_EQ(trials.size(), 13u);
  int fillers = 0;
  for (const auto& t : trials) {
    fillers += t.filler;
    ASSERT_TRUE(t.offset_device_us.has_value());
    // Stimulus shown for the protocol's 400 ms, within a frame.
    EXPECT_NEAR(static_cast<double>(*t.offset_device_us - t.onset_device_us), 400'000, 20'000)
        << t.position;
    if (!t.filler) {
      EXPECT_FALSE(t.roi_mask_path.empty());
    }
  }
  EXPECT_EQ(fillers, 4);
  EXPECT_TRUE(trials[0].filler && trials[1].filler);
  // Samples cover the session at 60 Hz on device time.
  const auto sessions = reader.sessions("S01");
  ASSERT_EQ(sessions.size(), 1u);
  const auto trace = reader.trial_samples(trials[5]);
  EXPECT_NEAR(static_cast<double>(trace.size()), 0.4 * 60, 3);
  const auto validations = reader.validations(sessions[0].id);
  ASSERT_FALSE(validations.empty());
  EXPECT_TRUE(validations.back().passed);
  EXPECT_EQ(validations.back().points.size(), 16u);
  EXPECT_EQ(reader.integrity_check(), "ok");
  // The calibration map is stored as its own JSON: read back, it maps each
  // point's raw mean onto the fitted position the session recorded.
  const auto calibrations = reader.calibrations(sessions[0].id);
  ASSERT_FALSE(calibrations.empty());
  const auto& cal = calibrations.back();
  EXPECT_EQ(cal.model, "quadratic");
  EXPECT_TRUE(cal.coefficients_x.empty());
  const auto map = tracker::QuadraticMap::from_json(cal.map_json, {"store", {}, {}});
  ASSERT_EQ(cal.points.size(), 13u);
  for (const auto& p : cal.points) {
    const ScreenPoint fitted = map.apply(p.raw_x, p.raw_y);
    EXPECT_NEAR(fitted.x_px, p.fitted_x_px, 1e-9);
    EXPECT_NEAR(fitted.y_px, p.fitted_y_px, 1e-9);
  }

  // The store as a trials table: every study trial, the gaze beside it,
  // read back by the trials-table reader as the same trials.
  const auto csv = dir_ / "export" / "trials.csv";
  std::filesystem::create_directories(csv.parent_path());
  const auto exported = persuade::testing::run_persuade(
      {"export", "trials", (dir_ / "study.sqlite").string(), "-o", csv.string(), "--json"});
  ASSERT_EQ(exported.exit_status, 0) << exported.err;
  EXPECT_EQ(exported.out, "{\"format\":\"trials\",\"output\":\"" + csv.string() +
                              "\",\"store\":\"" + (dir_ / "study.sqlite").string() +
                              "\",\"trials\":9}\n");
  const auto table = persuade::analysis::read_trials_table(csv);
  ASSERT_EQ(table.rows.size(), 9u);
  ASSERT_EQ(table.gaze_files.size(), 1u);
  EXPECT_EQ(table.gaze_files[0].filename(),
            "gaze-session-" + std::to_string(sessions[0].id) + ".tsv");
  const auto from_store = persuade::analysis::open_store_trials(dir_ / "study.sqlite", dir_ / "stimuli");
  for (std::size_t i = 0; i < table.rows.size(); ++i) {
    const auto& a = table.rows[i];
    const auto& b = from_store->trials()[i];
    EXPECT_EQ(a.subject, b.subject);
    EXPECT_EQ(a.trial, b.trial);
    EXPECT_EQ(a.interval.onset_us, b.interval.onset_us);
    EXPECT_EQ(a.interval.offset_us, b.interval.offset_us);
    EXPECT_EQ(a.drawn.x_px, b.drawn.x_px);
    EXPECT_EQ(a.stimulus, b.stimulus);
  }
}

TEST_F(SessionTest, DuplicateSubjectWithoutResumeIsRejected) {
  run("S01", false, 3);
  try {
    run("S01", false);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              (dir_ / "study.sqlite").string() +
                  ": subject 'S01' already exists (use --resume to continue their session)");
  }
}

TEST_F(SessionTest, ResumeAfterAnInterruptedTrialKeepsOneCompleteRecordPerPosition) {
  const auto first = run("S02", false, 6);
  EXPECT_TRUE(first.aborted);
  EXPECT_EQ(first.trials_completed, 5);
  const auto second = run("S02", true);
  EXPECT_EQ(second.first_position, 6);
  EXPECT_EQ(second.trials_completed, 8);
  const store::StoreReader reader(dir_ / "study.sqlite");
  const auto complete = reader.complete_trials();
  ASSERT_EQ(complete.size(), 13u);
  for (int i = 0; i < 13; ++i) EXPECT_EQ(complete[static_cast<std::size_t>(i)].position, i + 1);
  int attempts_at_6 = 0, incomplete = 0;
  for (const auto& t : reader.trial_attempts("S02")) {
    if (t.position == 6) ++attempts_at_6;
    if (t.status == store::TrialStatus::incomplete) ++incomplete;
  }
  EXPECT_EQ(attempts_at_6, 2);
  EXPECT_EQ(incomplete, 1);
  EXPECT_EQ(reader.sessions("S02").size(), 2u);
}

// The child kills itself with SIGKILL as trial 6 begins (PERSUADE_KILL_AT_TRIAL,
// a known point, not a race against a timer); what is checked are the
// store's invariants, which hold wherever the kill lands.
TEST_F(SessionTest, SigkillDuringTrialSixThenResumeLosesNoEarlierSample) {
  std::vector<std::string> args{PERSUADE_EXE,        "run",   (dir_ / "study.toml").string(),
                                "--subject",         "K1",    "--windowed",
                                "--virtual-subject", "--fast"};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  // No DISPLAY: a virtual subject's session is headless by default.
  std::vector<std::string> env_text{"PERSUADE_KILL_AT_TRIAL=6"};
  for (char** e = environ; *e != nullptr; ++e) {
    if (std::string_view(*e).rfind("DISPLAY=", 0) != 0) env_text.emplace_back(*e);
  }
  std::vector<char*> envp;
  for (auto& e : env_text) envp.push_back(e.data());
  envp.push_back(nullptr);
  pid_t pid = 0;
  ASSERT_EQ(posix_spawn(&pid, argv[0], nullptr, nullptr, argv.data(), envp.data()), 0);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) << "status " << status;

  // What the killed session left: trials 1-5 complete, trial 6 begun.
  int first_incomplete = 0;
  TimeUs last_complete_offset = 0;
  std::int64_t session_id = 0;
  {
    const store::StoreReader reader(dir_ / "study.sqlite");
    EXPECT_EQ(reader.integrity_check(), "ok");
    std::set<int> complete;
    for (const auto& t : reader.trial_attempts("K1")) {
      if (t.status != store::TrialStatus::complete) continue;
      complete.insert(t.position);
      last_complete_offset = std::max(last_complete_offset, t.offset_device_us.value_or(0));
    }
    while (complete.count(first_incomplete + 1)) ++first_incomplete;
    ++first_incomplete;
    EXPECT_EQ(first_incomplete, 6);
    session_id = reader.sessions("K1").at(0).id;
  }

  const auto resumed = persuade::testing::run_persuade({"run", (dir_ / "study.toml").string(),
                                                        "--subject", "K1", "--resume", "--windowed",
                                                        "--virtual-subject", "--fast", "--json"});
  ASSERT_EQ(resumed.exit_status, 0) << resumed.err;
  // Resume starts at the first position without a complete trial.
  EXPECT_NE(resumed.out.find("\"first_position\":" + std::to_string(first_incomplete)),
            std::string::npos)
      << resumed.out;
  const store::StoreReader reader(dir_ / "study.sqlite");
  EXPECT_EQ(reader.integrity_check(), "ok");
  EXPECT_EQ(reader.complete_trials().size(), 13u);
  const auto sessions = reader.sessions("K1");
  ASSERT_EQ(sessions.size(), 2u);
  ASSERT_EQ(sessions[0].id, session_id);
  // A completed trial commits after every sample queued before it: the
  // killed session's samples reach at least the last complete stimulus
  // offset, and their indices are contiguous (no hole).
  const auto raw = reader.raw_samples(session_id);
  ASSERT_FALSE(raw.empty());
  EXPECT_GE(raw.back().device_time_us, last_complete_offset);
  EXPECT_EQ(raw.front().index, 0);
  EXPECT_EQ(raw.back().index - raw.front().index + 1, static_cast<std::int64_t>(raw.size()));
}

TEST_F(SessionTest, ATrackerThatSendsNothingStopsTheSessionWithAMessage) {
  ManualClock clock(1'000'000);
  SilentTracker silent;
  auto subject = make_rehearsal_observer(protocol_.display, 7);
  SessionOptions o;
  o.subject = "R02";
  o.fullscreen = false;
  o.clock = &clock;
  o.tracker = &silent;
  o.tracker_uri = "silent:";
  o.virtual_subject = subject.get();
  o.headless = true;
  try {
    run_session(protocol_, o);
    FAIL() << "expected a RunError";
  } catch (const RunError& e) {
    EXPECT_STREQ(e.what(), "tracker silent:: no sample within 5 s of starting");
  }
  // Nothing was shown or stamped: no trial exists.
  const store::StoreReader reader(dir_ / "study.sqlite");
  EXPECT_TRUE(reader.complete_trials().empty());
}

namespace {

// Field by field, NaN equal to NaN (track loss has no position).
bool same_value(double a, double b) {
  return (std::isnan(a) && std::isnan(b)) || a == b;
}

// The two stores hold the same session of `subject`: samples, complete
// trials and messages, field by field.
void expect_same_recording(const std::filesystem::path& first, const std::filesystem::path& second,
                           const std::string& subject) {
  const store::StoreReader a(first), b(second);
  const auto sa = a.raw_samples(a.sessions(subject).at(0).id);
  const auto sb = b.raw_samples(b.sessions(subject).at(0).id);
  ASSERT_EQ(sa.size(), sb.size());
  ASSERT_GT(sa.size(), 600u);
  for (std::size_t i = 0; i < sa.size(); ++i) {
    ASSERT_EQ(sa[i].index, sb[i].index) << i;
    ASSERT_EQ(sa[i].device_time_us, sb[i].device_time_us) << i;
    ASSERT_EQ(sa[i].host_time_us, sb[i].host_time_us) << i;
    ASSERT_EQ(sa[i].flags, sb[i].flags) << i;
    ASSERT_TRUE(same_value(sa[i].raw_x, sb[i].raw_x) && same_value(sa[i].raw_y, sb[i].raw_y)) << i;
    ASSERT_TRUE(same_value(sa[i].x_px, sb[i].x_px) && same_value(sa[i].y_px, sb[i].y_px)) << i;
  }
  const auto ta = a.complete_trials(), tb = b.complete_trials();
  ASSERT_EQ(ta.size(), tb.size());
  for (std::size_t i = 0; i < ta.size(); ++i) {
    EXPECT_EQ(ta[i].onset_device_us, tb[i].onset_device_us) << i;
    EXPECT_EQ(ta[i].offset_device_us, tb[i].offset_device_us) << i;
    EXPECT_EQ(ta[i].image, tb[i].image) << i;
  }
  const auto ma = a.messages(a.sessions(subject).at(0).id);
  const auto mb = b.messages(b.sessions(subject).at(0).id);
  ASSERT_EQ(ma.size(), mb.size());
  for (std::size_t i = 0; i < ma.size(); ++i) {
    EXPECT_EQ(ma[i].message.text, mb[i].message.text) << i;
    EXPECT_EQ(ma[i].message.device_time_us, mb[i].message.device_time_us) << i;
  }
}

}  // namespace

// The experimenter's monitor draws after the subject's flips and never
// moves the clock: the same session with and without it records the same
// samples, trial times and messages.
TEST_F(SessionTest, TheGazeMonitorChangesNothingThatIsRecorded) {
  const auto plain = run("M1", false, 0, dir_ / "plain.sqlite", false);
  const auto watched = run("M1", false, 0, dir_ / "watched.sqlite", true);
  EXPECT_EQ(watched.trials_completed, 13);
  EXPECT_EQ(watched.samples, plain.samples);
  // It did draw: about 30 frames per second of the session (device time).
  EXPECT_EQ(plain.monitor_frames, 0);
  const double seconds = static_cast<double>(plain.samples) / 60.0;
  EXPECT_GT(static_cast<double>(watched.monitor_frames), 25 * seconds);
  EXPECT_LT(static_cast<double>(watched.monitor_frames), 31 * seconds);
  expect_same_recording(dir_ / "plain.sqlite", dir_ / "watched.sqlite", "M1");
}

// The two presenter backends run the same frame logic on the same clock: a
// session records the same samples, trials and messages through either.
TEST_F(SessionTest, HeadlessAndWindowPresentersRecordTheSameSession) {
  const auto headless = run("W1", false, 0, dir_ / "headless.sqlite", false, false);
  const auto window = run("W1", false, 0, dir_ / "window.sqlite", false, true);
  EXPECT_EQ(headless.trials_completed, 13);
  EXPECT_EQ(window.trials_completed, 13);
  EXPECT_EQ(window.samples, headless.samples);
  expect_same_recording(dir_ / "headless.sqlite", dir_ / "window.sqlite", "W1");
}

TEST_F(SessionTest, AHeadlessSessionNeedsAVirtualSubject) {
  SessionOptions o;
  o.subject = "H1";
  o.headless = true;
  try {
    run_session(protocol_, o);
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--virtual-subject"), std::string::npos) << e.what();
  }
}

TEST_F(SessionTest, RunWithMonitorFromTheCommandLine) {
  ASSERT_TRUE(persuade::testing::ensure_x_display())
      << "no X display and Xvfb could not be started";
  const auto r = persuade::testing::run_persuade(
      {"run", (dir_ / "study.toml").string(), "--subject", "C1", "--windowed", "--virtual-subject",
       "--fast", "--monitor", "--json"});
  ASSERT_EQ(r.exit_status, 0) << r.err;
  EXPECT_NE(r.out.find("\"trials_completed\":13"), std::string::npos) << r.out;
  const auto at = r.out.find("\"monitor_frames\":");
  ASSERT_NE(at, std::string::npos) << r.out;
  EXPECT_GT(std::stoll(r.out.substr(at + 17)), 100) << r.out;
}

// `persuade run --tracker gazepoint://... --virtual-subject --fast`: the
// virtual subject drives an in-process Open Gaze API emulator, read by the
// real gazepoint:// driver over TCP in lock step. The session has the same
// trials in the same order as the sim: session of the same seed, each
// stimulus shown as long and as soon after its drift check (within one
// frame), and the BIDS export names the device.
namespace {

// The trials of `b` against the sim: session `a` of the same seed: same
// images in the same order, each stimulus shown as long and as soon after
// its drift check, within one frame.
void expect_same_trials(const store::StoreReader& a_store, const store::StoreReader& b_store,
                        double frame_us) {
  const auto a = a_store.complete_trials(), b = b_store.complete_trials();
  ASSERT_EQ(a.size(), 13u);
  ASSERT_EQ(b.size(), a.size());
  // Each onset relative to the drift check passed just before it.
  const auto drift_passes = [](const store::StoreReader& r) {
    std::vector<TimeUs> t;
    for (const auto& m : r.messages(r.sessions("P01").at(0).id)) {
      if (m.message.text.rfind("drift_check_passed ", 0) == 0) t.push_back(m.message.device_time_us);
    }
    return t;
  };
  const auto pa = drift_passes(a_store), pb = drift_passes(b_store);
  ASSERT_EQ(pa.size(), 13u);
  ASSERT_EQ(pb.size(), 13u);
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(b[i].position, a[i].position);
    EXPECT_EQ(b[i].image, a[i].image) << "position " << a[i].position;
    EXPECT_NEAR(static_cast<double>(*b[i].offset_device_us - b[i].onset_device_us),
                static_cast<double>(*a[i].offset_device_us - a[i].onset_device_us), frame_us)
        << "position " << a[i].position;
    EXPECT_NEAR(static_cast<double>(b[i].onset_device_us - pb[i]),
                static_cast<double>(a[i].onset_device_us - pa[i]), frame_us)
        << "position " << a[i].position;
  }
}

}  // namespace

TEST_F(SessionTest, AGazepointSessionDrivenByTheVirtualSubjectMatchesTheSimSession) {
  const auto sim = run_virtual_session("sim:", "sim.sqlite");
  ASSERT_EQ(sim.exit_status, 0) << sim.err;
  const auto gp = run_virtual_session("gazepoint://127.0.0.1:0", "gp.sqlite");
  ASSERT_EQ(gp.exit_status, 0) << gp.err;
  const store::StoreReader sim_store(dir_ / "sim.sqlite"), gp_store(dir_ / "gp.sqlite");
  expect_same_trials(sim_store, gp_store, 1e6 / protocol_.display.refresh_hz);
  const auto session = gp_store.sessions("P01").at(0);
  EXPECT_DOUBLE_EQ(session.sampling_rate_hz, 150);
  EXPECT_EQ(gp_store.integrity_check(), "ok");
  // The server's calibration result is in the store, beside persuade's own.
  bool tracker_result = false;
  for (const auto& m : gp_store.messages(session.id))
    tracker_result |= m.message.text.rfind("tracker_calibration_result {", 0) == 0;
  EXPECT_TRUE(tracker_result);

  const auto bids = dir_ / "bids";
  const auto e = persuade::testing::run_persuade(
      {"export", "bids", (dir_ / "gp.sqlite").string(), "-o", bids.string()});
  ASSERT_EQ(e.exit_status, 0) << e.err;
  const auto sidecar = nlohmann::json::parse(persuade::testing::read_text(
      bids / "sub-P01/ses-1/beh/sub-P01_ses-1_task-freeviewing_run-3_recording-eye1_physio.json"));
  EXPECT_EQ(sidecar["Manufacturer"], "Gazepoint");
  EXPECT_EQ(sidecar["ManufacturersModelName"], "GP3HD");
  EXPECT_EQ(sidecar["SamplingFrequency"], 150.0);
}

// The same with `--tracker pupil://...`: the virtual subject drives an
// in-process Pupil Capture emulator (Pupil Remote + the IPC backbone on
// ZeroMQ sockets), read by the real pupil:// driver in lock step; the
// presenter draws the surface markers; the BIDS export names the device.
TEST_F(SessionTest, APupilSessionDrivenByTheVirtualSubjectMatchesTheSimSession) {
  const auto sim = run_virtual_session("sim:", "sim.sqlite");
  ASSERT_EQ(sim.exit_status, 0) << sim.err;
  const auto pupil = run_virtual_session("pupil://127.0.0.1:0", "pupil.sqlite");
  ASSERT_EQ(pupil.exit_status, 0) << pupil.err;
  const store::StoreReader sim_store(dir_ / "sim.sqlite"), pupil_store(dir_ / "pupil.sqlite");
  expect_same_trials(sim_store, pupil_store, 1e6 / protocol_.display.refresh_hz);
  // Each stimulus was drawn (and stored) where the presenter puts it with
  // the markers on: the sim session's own-size rectangle, shrunk if it
  // would cover a marker.
  stimulus::PresenterConfig with_markers;
  with_markers.width_px = protocol_.display.width_px;
  with_markers.height_px = protocol_.display.height_px;
  with_markers.surface_markers = true;
  const auto sim_trials = sim_store.complete_trials(), pupil_trials = pupil_store.complete_trials();
  ASSERT_EQ(pupil_trials.size(), sim_trials.size());
  for (std::size_t i = 0; i < sim_trials.size(); ++i) {
    const ScreenRect& own = sim_trials[i].placement;
    const ScreenRect expected = stimulus::stimulus_rect(
        with_markers, static_cast<int>(own.width_px), static_cast<int>(own.height_px));
    const ScreenRect& got = pupil_trials[i].placement;
    EXPECT_EQ(got.x_px, expected.x_px) << "position " << sim_trials[i].position;
    EXPECT_EQ(got.y_px, expected.y_px);
    EXPECT_EQ(got.width_px, expected.width_px);
    EXPECT_EQ(got.height_px, expected.height_px);
  }
  const auto session = pupil_store.sessions("P01").at(0);
  EXPECT_DOUBLE_EQ(session.sampling_rate_hz, 200);
  EXPECT_EQ(pupil_store.integrity_check(), "ok");
  bool info = false;
  for (const auto& m : pupil_store.messages(session.id))
    info |= m.message.text.rfind("tracker_info manufacturer=Pupil_Labs model=Core", 0) == 0;
  EXPECT_TRUE(info);
  // Every stored sample has the gaze's confidence; below 0.6 it is track loss.
  std::int64_t samples = 0;
  pupil_store.for_each_sample(session.id, INT64_MIN, INT64_MAX, [&](const GazeSample& g) {
    ++samples;
    ASSERT_TRUE(g.confidence >= 0 && g.confidence <= 1) << g.index;
    const bool low = g.confidence < 0.6;
    EXPECT_EQ(low, (g.flags & kSampleTrackLost) != 0) << g.index;
  });
  EXPECT_GT(samples, 5'000);

  const auto bids = dir_ / "bids";
  const auto e = persuade::testing::run_persuade(
      {"export", "bids", (dir_ / "pupil.sqlite").string(), "-o", bids.string()});
  ASSERT_EQ(e.exit_status, 0) << e.err;
  const auto sidecar = nlohmann::json::parse(persuade::testing::read_text(
      bids / "sub-P01/ses-1/beh/sub-P01_ses-1_task-freeviewing_run-3_recording-eye1_physio.json"));
  EXPECT_EQ(sidecar["Manufacturer"], "Pupil Labs");
  EXPECT_EQ(sidecar["ManufacturersModelName"], "Pupil Core");
  EXPECT_EQ(sidecar["SamplingFrequency"], 200.0);
  EXPECT_EQ(sidecar["Columns"].back(), "confidence");
}
