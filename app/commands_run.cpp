// persuade run: one subject's session (calibration, validation, trials).
#include <signal.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <iostream>

#include "cli_support.hpp"
#include "commands.hpp"
#include "persuade/core/error.hpp"
#include "persuade/protocols/observer.hpp"
#include "persuade/protocols/protocol.hpp"
#include "persuade/protocols/session.hpp"
#include "persuade/stimulus/presenter.hpp"
#include "persuade/tracker/lockstep.hpp"
#include "persuade/tracker/pupil_protocol.hpp"
#include "persuade/tracker/tracker.hpp"

namespace persuade::app {
namespace {

// Fault injection for the crash tests (docs/reliability.md): with
// PERSUADE_KILL_AT_TRIAL=N the process kills itself with SIGKILL when trial
// position N begins (its store record exists, its stimulus is not shown),
// a known point instead of a race against a timer.
int kill_at_trial() {
  const char* value = std::getenv("PERSUADE_KILL_AT_TRIAL");
  return value != nullptr ? std::atoi(value) : 0;
}

// The experimenter's status line on stderr (redrawn in place on a terminal,
// one line per change of phase otherwise).
class StatusLine final : public protocols::SessionObserver {
 public:
  explicit StatusLine(bool quiet) : quiet_(quiet), tty_(::isatty(STDERR_FILENO) != 0) {}
  ~StatusLine() override {
    if (open_) std::fputc('\n', stderr);
  }
  void on_status(const protocols::SessionStatus& s) override {
    if (kill_at_trial_ > 0 && s.phase == protocols::SessionPhase::trial && s.trial == kill_at_trial_) ::raise(SIGKILL);
    if (quiet_) return;
    const std::string line = protocols::format_status(s);
    if (tty_) {
      std::fprintf(stderr, "\r\033[K%s", line.c_str());
      open_ = true;
    } else if (s.phase != last_phase_ || s.trial != last_trial_) {
      std::fprintf(stderr, "%s\n", line.c_str());
    }
    last_phase_ = s.phase;
    last_trial_ = s.trial;
  }
  void on_note(const std::string& line) override {
    if (quiet_) return;
    if (open_) std::fputc('\n', stderr);
    open_ = false;
    std::fprintf(stderr, "%s\n", line.c_str());
  }

 private:
  bool quiet_, tty_;
  int kill_at_trial_ = kill_at_trial();
  bool open_ = false;
  protocols::SessionPhase last_phase_ = protocols::SessionPhase::starting;
  int last_trial_ = -1;
};

// The option's name leads the message, as for every other bad option.
stimulus::PresenterBackend presenter_backend(const std::string& name) {
  try {
    return stimulus::parse_presenter_backend(name);
  } catch (const InputError& e) {
    throw InputError(std::string("--presenter: ") + e.what());
  }
}

/// The pupil:// case of emulated_network_tracker: Pupil Remote of the
/// in-process emulator listens at the URI's address.
std::unique_ptr<tracker::Tracker> emulated_pupil_tracker(const tracker::TrackerUri& uri,
                                                         const protocols::Protocol& protocol,
                                                         protocols::VirtualSubject& subject,
                                                         std::uint64_t seed, Clock& clock,
                                                         tracker::LockstepClock* lockstep) {
  uri.check_params({"rate", "surface"});
  tracker::EmulatedPupilConfig c;
  if (uri.path.rfind("//", 0) != 0) uri.fail("address", "expected pupil://HOST[:PORT]");
  c.address = tracker::parse_host_port(std::string_view(uri.path).substr(2),
                                       tracker::kPupilRemoteDefaultPort, "address");
  c.rate_hz = uri.number("rate", 200);
  if (!(c.rate_hz > 0 && c.rate_hz <= 10000)) uri.fail("rate", "expected 0 < rate <= 10000 Hz");
  c.world_rate_hz = std::min(c.world_rate_hz, c.rate_hz);
  if (const std::string* s = uri.find("surface")) c.surface = *s;
  c.width_px = protocol.display.width_px;
  c.height_px = protocol.display.height_px;
  c.seed = seed;
  c.gaze = subject.gaze();
  return std::make_unique<tracker::EmulatedPupilTracker>(c, clock, lockstep);
}

/// With --virtual-subject and a network tracker's URI, the subject drives an
/// in-process emulator of that tracker listening at the URI's address (port
/// 0: any free port), read by the real driver over the socket, as the demo
/// drives the ISCAN emulator: in lock step with --fast, else in real time.
std::unique_ptr<tracker::Tracker> emulated_network_tracker(const std::string& uri_text,
                                                           const protocols::Protocol& protocol,
                                                           protocols::VirtualSubject& subject,
                                                           std::uint64_t seed, Clock& clock,
                                                           tracker::LockstepClock* lockstep) {
  const auto uri = tracker::TrackerUri::parse(uri_text);
  if (uri.scheme == "pupil")
    return emulated_pupil_tracker(uri, protocol, subject, seed, clock, lockstep);
  if (uri.scheme != "gazepoint") return nullptr;
  uri.check_params({"rate"});
  tracker::EmulatedGazepointConfig c;
  if (uri.path.rfind("//", 0) != 0) uri.fail("address", "expected gazepoint://HOST[:PORT]");
  c.address = tracker::parse_host_port(std::string_view(uri.path).substr(2), 4242, "address");
  c.rate_hz = uri.number("rate", 150);
  if (!(c.rate_hz > 0 && c.rate_hz <= 10000)) uri.fail("rate", "expected 0 < rate <= 10000 Hz");
  c.width_px = protocol.display.width_px;
  c.height_px = protocol.display.height_px;
  c.seed = seed;
  c.gaze = subject.gaze();
  return std::make_unique<tracker::EmulatedGazepointTracker>(c, clock, lockstep);
}

}  // namespace

void register_run_command(CLI::App& root) {
  struct Options {
    std::string protocol;
    protocols::SessionOptions session;
    std::string store, stimuli, frames_log, presenter;
    bool windowed = false, virtual_subject = false, fast = false, json = false;
    std::uint64_t virtual_seed = 1;
  };
  auto opts = std::make_shared<Options>();
  auto* cmd = root.add_subcommand(
      "run", "Run one subject's session: calibration, validation, trials, into the store");
  cmd->add_option("PROTOCOL", opts->protocol, "Protocol file (TOML); its stimuli must be built")
      ->required();
  cmd->add_option("--subject", opts->session.subject, "Pseudonymous subject code")->required();
  cmd->add_option("--tracker", opts->session.tracker_uri, "Tracker URI (default: the protocol's)");
  cmd->add_option("--store", opts->store, "Recording store (default: the protocol's)");
  cmd->add_option("--stimuli", opts->stimuli, "Stimulus folder (default: the protocol's)");
  cmd->add_flag("--resume", opts->session.resume,
                "Continue a killed session at the first unfinished trial");
  cmd->add_flag("--windowed", opts->windowed, "A window at (0,0) instead of full screen");
  cmd->add_option("--frames-log", opts->frames_log, "Write one line per presented frame (TSV)");
  cmd->add_flag("--virtual-subject", opts->virtual_subject,
                "Let a simulated subject look and click, for rehearsals (sim:, or an in-process "
                "emulator of a gazepoint:// or pupil:// tracker at the URI's address)");
  cmd->add_flag("--fast", opts->fast,
                "With --virtual-subject: run on device time as fast as the machine allows");
  cmd->add_option("--virtual-seed", opts->virtual_seed, "Seed of the simulated subject")
      ->capture_default_str();
  cmd->add_option("--presenter", opts->presenter,
                  "window (X display) or headless (no display; needs --virtual-subject); "
                  "default: headless with --virtual-subject, else window");
  cmd->add_flag("--monitor", opts->session.monitor,
                "Open a second window for the experimenter: live gaze over the subject's screen");
  cmd->add_flag("--json", opts->json, "Print one JSON object with the outcome on stdout");
  cmd->callback([opts] {
    const auto protocol = protocols::load_protocol(opts->protocol);
    auto& s = opts->session;
    s.store = opts->store;
    s.stimuli = opts->stimuli;
    s.frames_log = opts->frames_log;
    s.fullscreen = !opts->windowed;
    StatusLine status(opts->json);
    s.observer = &status;
    if (opts->fast && !opts->virtual_subject) {
      throw InputError("--fast needs --virtual-subject (a real subject runs in real time)");
    }
    // A virtual subject needs no screen anyone looks at: headless unless asked.
    const auto backend = opts->presenter.empty()
                             ? (opts->virtual_subject ? stimulus::PresenterBackend::headless
                                                      : stimulus::PresenterBackend::window)
                             : presenter_backend(opts->presenter);
    s.headless = backend == stimulus::PresenterBackend::headless;
    ManualClock fast_clock(1'000'000);
    tracker::LockstepClock lockstep_clock(1'000'000);  // the leader is this thread
    SteadyClock steady_clock;
    if (opts->fast) s.clock = &fast_clock;
    std::unique_ptr<protocols::VirtualSubject> subject;
    std::unique_ptr<tracker::Tracker> emulated;
    if (opts->virtual_subject) {
      subject = protocols::make_rehearsal_observer(protocol.display, opts->virtual_seed);
      s.virtual_subject = subject.get();
      const std::string uri = s.tracker_uri.empty() ? protocol.tracker_uri : s.tracker_uri;
      Clock& clock = opts->fast ? static_cast<Clock&>(lockstep_clock) : steady_clock;
      emulated = emulated_network_tracker(uri, protocol, *subject, opts->virtual_seed, clock,
                                          opts->fast ? &lockstep_clock : nullptr);
      if (emulated) {
        s.tracker = emulated.get();
        s.tracker_uri = uri;
        s.clock = &clock;
      }
    }
    const auto out = protocols::run_session(protocol, s);
    if (emulated) emulated->stop();
    if (opts->json) {
      print_json({{"subject", out.subject},
                  {"order_slot", out.order_slot},
                  {"session_id", out.session_id},
                  {"first_position", out.first_position},
                  {"trials_completed", out.trials_completed},
                  {"excluded", out.excluded},
                  {"exclusion_reason", out.exclusion_reason},
                  {"aborted", out.aborted},
                  {"recalibrations", out.recalibrations},
                  {"drift_failures", out.drift_failures},
                  {"samples", out.samples},
                  {"monitor_frames", out.monitor_frames}});
    } else {
      std::printf("%s: %d trials completed from position %d (order slot %d)%s\n",
                  out.subject.c_str(), out.trials_completed, out.first_position, out.order_slot + 1,
                  out.excluded ? (", excluded: " + out.exclusion_reason).c_str()
                               : (out.aborted ? ", aborted" : ""));
    }
    if (out.aborted) throw ExitRequest{1};
  });
}

}  // namespace persuade::app
