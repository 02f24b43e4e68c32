#include "persuade/protocols/virtual_study.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <numeric>
#include <optional>
#include <set>

#include "persuade/core/atomic_output.hpp"
#include "persuade/core/error.hpp"
#include "persuade/store/store_reader.hpp"
#include "persuade/core/version.hpp"
#include "persuade/protocols/orders.hpp"
#include "persuade/tracker/lockstep.hpp"
#include "persuade/tracker/sim.hpp"

namespace persuade::protocols {
namespace fs = std::filesystem;

namespace {

using Seconds = std::chrono::duration<double>;

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return Seconds(std::chrono::steady_clock::now() - t0).count();
}

fs::path write_protocol(const fs::path& dir) {
  const fs::path file = dir / std::string(kDefaultProtocolFile);
  const std::string text(default_protocol_text());
  std::error_code ec;
  if (!fs::exists(file, ec) || read_file(file) != text) write_file_atomically(file, text);
  return file;
}

nlohmann::json orders_json(const OrderPlan& plan) {
  nlohmann::json subjects = nlohmann::json::array();
  for (const auto& s : plan.subjects) {
    nlohmann::json trials = nlohmann::json::array();
    for (const auto& t : s.trials) {
      trials.push_back({{"position", t.position},
                        {"image_set", t.image.is_filler() ? "filler" : t.image.image_set},
                        {"method", std::string(to_string(t.image.method))},
                        {"region", t.analysis_region},
                        {"filler", t.image.is_filler()},
                        {"image", t.image.key()}});
    }
    subjects.push_back({{"order_slot", s.index}, {"trials", trials}});
  }
  nlohmann::json checks = nlohmann::json::array();
  for (const auto& c : plan.checks) {
    checks.push_back(
        {{"name", c.name}, {"measured", c.measured}, {"required", c.required}, {"ok", c.ok}});
  }
  return {{"seed", plan.seed}, {"subjects", subjects}, {"checks", checks}};
}

std::string session_key(const VirtualStudyOptions& o, const Protocol& p,
                        const StimulusManifest& m) {
  std::string text = "seed=" + std::to_string(o.seed) + "\nrealtime=" + std::to_string(o.realtime) +
                     "\nprotocol=" + p.sha256 + "\nprogram=" + std::string(version()) +
                     "\nsubject_model=" + o.subject_model;
  for (const auto& img : m.images) text += "\n" + img.id.key() + "=" + img.sha256;
  return sha256_hex(text);
}

void remove_store(const fs::path& store) {
  std::error_code ec;
  for (const char* suffix : {"", "-wal", "-shm", "-journal"}) {
    fs::remove(fs::path(store.string() + suffix), ec);
  }
}

// Positions with a complete attempt.
int complete_positions(const store::StoreReader& reader, const std::string& code) {
  std::set<int> done;
  for (const auto& t : reader.trial_attempts(code)) {
    if (t.status == store::TrialStatus::complete) done.insert(t.position);
  }
  return static_cast<int>(done.size());
}

struct Recruiting {
  const VirtualStudyOptions& o;
  VirtualStudyResult& r;
  const StimulusManifest& manifest;
  std::shared_ptr<AttentionMapCache> maps = std::make_shared<AttentionMapCache>();

  RecruitOutcome run_one(const VirtualSubjectParams& params, bool resume) {
    RecruitOutcome out;
    out.params = params;
    const auto t0 = std::chrono::steady_clock::now();
    const Protocol& p = r.protocol;
    auto subject = o.make_subject
                       ? o.make_subject(params, p, manifest)
                       : std::make_unique<VirtualObserver>(params.observer, p.display, maps);
    tracker::EmulatedIscanConfig ec;
    ec.rate_hz = 60;  // the ISCAN ETL-500's rate (paper §6.2)
    ec.width_px = p.display.width_px;
    ec.height_px = p.display.height_px;
    ec.noise_px = 0;  // the observer's own fixational noise is the eye's
    ec.seed = params.seed ^ 0x9e3779b97f4a7c15ULL;
    ec.gaze = subject->gaze();
    tracker::LockstepClock lockstep(1'000'000);
    SteadyClock steady;
    Clock& clock = o.realtime ? static_cast<Clock&>(steady) : lockstep;
    tracker::EmulatedIscanTracker chain(ec, clock, o.realtime ? nullptr : &lockstep);
    SessionOptions so;
    so.subject = params.code;
    so.tracker_uri = "iscan:" + chain.pty_path() +
                     "?rate=60&words=x,y,pupil,seq (in-process ISCAN emulator, " +
                     (o.realtime ? "real time)" : "lock-step device time)");
    so.tracker = &chain;
    so.store = r.store;
    so.stimuli = r.stimuli_dir;
    so.resume = resume;
    so.fullscreen = false;
    so.headless = true;  // virtual subjects need no window and no X display
    so.clock = &clock;
    so.virtual_subject = subject.get();
    so.redraw_only_on_change = !o.realtime;
    so.observer = o.session_observer;
    const SessionOutcome s = run_session(p, so);
    chain.stop();
    const auto stats = chain.stats();
    out.excluded = s.excluded;
    out.exclusion_reason = s.exclusion_reason;
    out.order_slot = s.order_slot;
    out.samples = s.samples;
    out.records_sent = chain.records_sent();
    out.records_lost = stats.sequence_missing + stats.parse_losses() + stats.queue_overflows;
    out.device_seconds = static_cast<double>(s.samples) / 60.0;
    out.recalibrations = s.recalibrations;
    out.wall_seconds = seconds_since(t0);
    if (s.aborted) throw RunError("session of " + params.code + " was aborted");
    return out;
  }

  void run() {
    Progress* progress = o.progress;
    const int limit = o.max_recruits > 0 ? o.max_recruits : 3 * o.subjects + 3;
    if (progress) progress->stage("sessions", o.subjects);
    for (int number = 1; r.included < o.subjects; ++number) {
      if (number > limit) {
        throw RunError("only " + std::to_string(r.included) + " of " + std::to_string(number - 1) +
                       " virtual subjects passed validation (wanted " + std::to_string(o.subjects) +
                       ")");
      }
      const VirtualSubjectParams params = draw_subject_params(o.seed, number);
      RecruitOutcome out;
      std::optional<store::SubjectRecord> existing;
      int done = 0;
      if (fs::exists(r.store)) {
        const store::StoreReader reader(r.store);
        existing = reader.subject(params.code);
        if (existing) done = complete_positions(reader, params.code);
      }
      const int trials = r.protocol.ordering.trials;
      if (existing && (existing->status == store::SubjectStatus::excluded || done >= trials)) {
        out.params = params;
        out.reused = true;
        out.excluded = existing->status == store::SubjectStatus::excluded;
        out.exclusion_reason = existing->exclusion_reason;
        out.order_slot = static_cast<int>(existing->order_index);
      } else {
        out = run_one(params, existing.has_value());
      }
      if (out.excluded) {
        ++r.excluded;
        if (progress)
          progress->note(params.code + " excluded" + (out.reused ? " (earlier run)" : "") + ": " +
                         out.exclusion_reason);
      } else {
        ++r.included;
      }
      r.recruits.push_back(out);
      if (progress) progress->advance(r.included);
    }
  }
};

}  // namespace

VirtualSubjectParams draw_subject_params(std::uint64_t study_seed, int number) {
  VirtualSubjectParams v;
  v.number = number;
  char code[16];
  std::snprintf(code, sizeof code, "v%03d", number);
  v.code = code;
  v.observer = observer_population(number, study_seed).back();
  v.seed = v.observer.seed;
  return v;
}

void VirtualStudyOptions::validate() const {
  // Fewer than 4 subjects leave the per-set ANOVAs (method x region) no
  // residual degrees of freedom.
  if (subjects < 4 || subjects > 1000) {
    throw InputError("--subjects: expected 4 to 1000 included subjects, got " +
                     std::to_string(subjects));
  }
}

VirtualStudyResult run_virtual_study(const VirtualStudyOptions& o) {
  o.validate();
  VirtualStudyResult r;
  r.subject_model = o.subject_model;
  fs::create_directories(o.dir);
  Progress* progress = o.progress;

  // Stage 1: protocol + stimuli (cached by protocols::build_stimuli).
  auto t0 = std::chrono::steady_clock::now();
  r.protocol_file = write_protocol(o.dir);
  r.protocol = load_protocol(r.protocol_file);
  r.stimuli_dir = r.protocol.resolve(r.protocol.stimulus_dir);
  r.store = r.protocol.resolve(r.protocol.store);
  BuildOptions bo;
  bo.directory = r.stimuli_dir;
  bo.progress = progress;
  const StimulusManifest manifest = build_stimuli(r.protocol, bo, &r.stimuli);
  r.stimuli_seconds = seconds_since(t0);

  // Stage 2: counterbalanced orders (the runner assigns them by slot).
  t0 = std::chrono::steady_clock::now();
  if (progress) progress->stage("orders", 1);
  const int period = balance_period(r.protocol);
  const int slots = (o.subjects + period - 1) / period * period;
  const OrderPlan plan = generate_orders(r.protocol, slots, r.protocol.ordering.seed);
  r.orders_json = o.dir / "orders.json";
  write_file_atomically(r.orders_json, orders_json(plan).dump(2) + "\n");
  if (progress) progress->advance(1);
  r.orders_seconds = seconds_since(t0);

  // Stage 3: sessions. A store from other session parameters is replaced.
  t0 = std::chrono::steady_clock::now();
  r.session_key = session_key(o, r.protocol, manifest);
  const fs::path key_file = o.dir / "sessions.json";
  std::string old_key;
  std::error_code ec;
  if (fs::exists(key_file, ec)) {
    try {
      old_key = nlohmann::json::parse(read_file(key_file)).value("session_key", "");
    } catch (const nlohmann::json::exception&) {
      old_key.clear();
    }
  }
  r.store_reused = old_key == r.session_key && fs::exists(r.store, ec);
  if (!r.store_reused) remove_store(r.store);
  write_file_atomically(key_file, nlohmann::json{{"session_key", r.session_key},
                                                 {"seed", o.seed},
                                                 {"realtime", o.realtime},
                                                 {"subject_model", o.subject_model},
                                                 {"protocol_sha256", r.protocol.sha256},
                                                 {"program_version", std::string(version())}}
                                          .dump(2) +
                                      "\n");
  Recruiting{o, r, manifest}.run();
  r.sessions_seconds = seconds_since(t0);
  return r;
}

}  // namespace persuade::protocols
