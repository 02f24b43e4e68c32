#pragma once
// A virtual study (`persuade demo`, stages 1-3; docs/demo.md): the embedded
// paper protocol written to DIR, its stimuli built (cached), the
// counterbalanced orders, and every virtual subject's session run through
// the real presenter and the emulated ISCAN chain (tracker/lockstep.hpp)
// into DIR/study.sqlite. Subjects are recruited until `subjects` are
// included; those failing validation are excluded (recorded in the store)
// and their order slot goes to the next recruit.
//
// Reuse: the stimulus cache (protocols/stimuli.hpp) and, when
// DIR/sessions.json holds the same session key (seed, mode, protocol and
// stimulus hashes, program version), every subject already finished in the
// store. Any other key starts a fresh store.
//
// Thread safety: run_virtual_study drives the presenter: call it from the
// main thread.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "persuade/core/progress.hpp"
#include "persuade/protocols/protocol.hpp"
#include "persuade/protocols/session.hpp"
#include "persuade/protocols/stimuli.hpp"

namespace persuade::protocols {

/// The paper's protocol (protocols/kim-varshney-2008.toml), compiled in.
std::string_view default_protocol_text();
constexpr std::string_view kDefaultProtocolFile = "kim-varshney-2008.toml";

/// One recruit's own parameters, drawn from (seed, number) only, so recruit
/// k is the same person in every run with that seed.
struct VirtualSubjectParams {
  int number = 1;    ///< 1-based recruitment order
  std::string code;  ///< "v001"
  std::uint64_t seed = 0;
  double eye_noise_px = 0;    ///< tracker-side noise, SD per axis (VirtualEye)
  double drift_px_per_s = 0;  ///< slow head/eye drift after calibration
  double drift_direction_rad = 0;
};

VirtualSubjectParams draw_subject_params(std::uint64_t study_seed, int number);

/// Makes the virtual subject that looks and clicks for one recruit. The
/// default (nullptr in the options) is protocols::make_steered_subject.
using SubjectFactory = std::function<std::unique_ptr<VirtualSubject>(
    const VirtualSubjectParams&, const Protocol&, const StimulusManifest&)>;

struct VirtualStudyOptions {
  std::filesystem::path dir;
  int subjects = 18;  ///< included subjects wanted
  std::uint64_t seed = 1;
  bool realtime = false;  ///< pace sessions like real ones (SteadyClock)
  int max_recruits = 0;   ///< 0: 3 x subjects + 3
  SubjectFactory make_subject;
  /// Extra text that identifies what the subject factory does (part of the
  /// session key, so a changed observer model never reuses old sessions).
  std::string subject_model = "steered";
  Progress* progress = nullptr;
  SessionObserver* session_observer = nullptr;  ///< per-session status lines
};

struct RecruitOutcome {
  VirtualSubjectParams params;
  bool reused = false;  ///< already in the store from an earlier run
  bool excluded = false;
  std::string exclusion_reason;
  int order_slot = 0;
  std::int64_t samples = 0;
  std::int64_t records_sent = 0;  ///< by the emulator (this run)
  std::int64_t records_lost = 0;  ///< sequence gaps + parse losses + queue overflows
  double wall_seconds = 0;        ///< this run
  double device_seconds = 0;      ///< session length on device time
  int recalibrations = 0;
};

struct VirtualStudyResult {
  std::filesystem::path protocol_file;
  std::filesystem::path stimuli_dir;
  std::filesystem::path store;
  std::filesystem::path orders_json;
  Protocol protocol;
  BuildReport stimuli;
  std::vector<RecruitOutcome> recruits;
  int included = 0;
  int excluded = 0;
  bool store_reused = false;
  double stimuli_seconds = 0, orders_seconds = 0, sessions_seconds = 0;
  std::string session_key;
  std::string subject_model;  ///< VirtualStudyOptions::subject_model
};

/// Runs stages 1-3. Throws InputError (bad options, DIR not a demo folder)
/// or RunError (display, device or disk failure; too many exclusions).
VirtualStudyResult run_virtual_study(const VirtualStudyOptions& options);

/// Ensures an X display for the presenter: when $DISPLAY is unset (or
/// `private_server`), starts a private Xvfb 1280x1024x24 and points DISPLAY
/// at it for the life of the returned handle. Throws RunError when neither
/// works.
class XDisplayLease {
 public:
  explicit XDisplayLease(bool private_server);
  ~XDisplayLease();
  XDisplayLease(const XDisplayLease&) = delete;
  XDisplayLease& operator=(const XDisplayLease&) = delete;
  std::string display() const { return display_; }
  bool started_xvfb() const { return pid_ > 0; }

 private:
  int pid_ = 0;
  std::string display_;
  std::string previous_;
  bool had_previous_ = false;
};

}  // namespace persuade::protocols
