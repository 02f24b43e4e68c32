// persuade tracker list | emulate | record | calibrate
#include <signal.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <sstream>
#include <thread>
#include <tuple>

#include <nlohmann/json.hpp>

#include "cli_support.hpp"
#include "commands.hpp"
#include "persuade/core/atomic_output.hpp"
#include "persuade/core/display.hpp"
#include "persuade/core/error.hpp"
#include "persuade/store/recording_store.hpp"
#include "persuade/core/text.hpp"
#include "persuade/core/version.hpp"
#include "persuade/tracker/calibration.hpp"
#include "persuade/tracker/emulator.hpp"
#include "persuade/tracker/gazepoint_emulator.hpp"
#include "persuade/tracker/gazepoint_tracker.hpp"
#include "persuade/tracker/port.hpp"
#include "persuade/tracker/pupil_emulator.hpp"
#include "persuade/tracker/pupil_tracker.hpp"
#include "persuade/tracker/recorder.hpp"
#include "persuade/tracker/recording.hpp"
#include "persuade/tracker/sim.hpp"
#include "persuade/tracker/tracker.hpp"

namespace persuade::app {
namespace {

using nlohmann::json;
namespace tr = persuade::tracker;

std::atomic<bool> g_interrupted{false};
static_assert(std::atomic<bool>::is_always_lock_free);

void on_signal(int) {
  g_interrupted.store(true);
}

/// SIGINT/SIGTERM end the command's loop cleanly (outputs are committed).
void catch_interrupts() {
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

std::string hex4(int v) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "%04x", v);
  return buf;
}

// ---- list ----

/// Network trackers answering on this machine.
struct NetworkTracker {
  std::string uri, protocol, model;
};

std::vector<NetworkTracker> find_network_trackers(int gazepoint_port, int pupil_port) {
  std::vector<NetworkTracker> found;
  const tr::HostPort gp{"127.0.0.1", gazepoint_port};
  if (const auto product = tr::probe_gazepoint(gp, 500)) {
    found.push_back({"gazepoint://" + gp.text(), "gazepoint", *product});
  }
  const tr::HostPort pupil{"127.0.0.1", pupil_port};
  if (const auto version = tr::probe_pupil(pupil, 500)) {
    const std::string_view v = text::trim(*version);
    found.push_back({"pupil://" + pupil.text(), "pupil",
                     "Core (Pupil Capture " + std::string(v.substr(0, v.find(' '))) + ")"});
  }
  return found;
}

void run_list(bool as_json, int gazepoint_port, int pupil_port) {
  const auto ports = tr::list_serial_ports();
  const auto usb = tr::list_usb_devices();
  const auto network = find_network_trackers(gazepoint_port, pupil_port);
  if (as_json) {
    json j;
    j["network"] = json::array();
    for (const auto& n : network) {
      j["network"].push_back({{"uri", n.uri}, {"protocol", n.protocol}, {"model", n.model}});
    }
    j["ports"] = json::array();
    for (const auto& p : ports) {
      json e{{"path", p.path}, {"description", p.description}, {"transport", p.transport}};
      if (p.usb_vendor_id) e["usb_vendor_id"] = hex4(*p.usb_vendor_id);
      if (p.usb_product_id) e["usb_product_id"] = hex4(*p.usb_product_id);
      if (!p.usb_manufacturer.empty()) e["usb_manufacturer"] = p.usb_manufacturer;
      if (!p.usb_product.empty()) e["usb_product"] = p.usb_product;
      if (!p.usb_serial.empty()) e["usb_serial"] = p.usb_serial;
      j["ports"].push_back(e);
    }
    j["usb_devices"] = json::array();
    for (const auto& d : usb) {
      j["usb_devices"].push_back({{"vendor_id", hex4(d.vendor_id)},
                                  {"product_id", hex4(d.product_id)},
                                  {"bus", d.bus},
                                  {"address", d.address}});
    }
    j["usb_hotplug"] = tr::usb_hotplug_supported();
    print_json(j);
    return;
  }
  std::cout << "serial ports: " << ports.size() << '\n';
  for (const auto& p : ports) {
    std::cout << "  " << p.path << "  " << p.transport;
    if (p.usb_vendor_id && p.usb_product_id) {
      std::cout << "  usb " << hex4(*p.usb_vendor_id) << ':' << hex4(*p.usb_product_id);
    }
    if (!p.description.empty()) std::cout << "  " << p.description;
    std::cout << '\n';
  }
  std::cout << "usb devices: " << usb.size() << '\n';
  for (const auto& d : usb) {
    std::cout << "  bus " << d.bus << " address " << d.address << "  " << hex4(d.vendor_id) << ':'
              << hex4(d.product_id) << '\n';
  }
  std::cout << "usb hot-plug: " << (tr::usb_hotplug_supported() ? "supported" : "not supported")
            << '\n';
  std::cout << "network trackers on this machine: " << network.size() << '\n';
  for (const auto& n : network) {
    std::cout << "  " << n.uri << "  " << n.protocol << ' ' << n.model << '\n';
  }
}

// ---- emulate ----

struct EmulateOptions {
  std::string protocol = "iscan";
  std::string host = "127.0.0.1";
  int port = tr::kOpenGazeDefaultPort;
  int width = 1280, height = 1024;
  bool rate_given = false, port_given = false;
  double world_rate = 30;
  std::string surface = "screen";
  std::string link;
  double rate = 60;
  int baud = 115200;
  std::string gaze;
  double seconds = 0;
  std::string faults;
  int sequence_word = -1;
  int words = 3;
  std::uint64_t seed = 1;
  double noise_px = 0;
  bool no_wait = false;
  bool json = false;
};

// The fault plan's effects every emulator reports (ISCAN, Gazepoint,
// Pupil), under the same JSON names.
template <class Summary>
json fault_counters_json(const Summary& s) {
  return {{"started", s.started},
          {"records_generated", s.records_generated},
          {"records_sent", s.records_sent},
          {"records_truncated", s.records_truncated},
          {"records_stalled", s.records_stalled},
          {"records_during_hangup", s.records_during_hangup},
          {"garbage_bytes", s.garbage_bytes},
          {"garbage_runs", s.garbage_runs},
          {"hangups", s.hangups}};
}

json emulator_summary_json(const tr::EmulatorSummary& s, const std::string& link) {
  json j = fault_counters_json(s);
  j["pty"] = s.pty_path;
  j["link"] = link;
  j["bytes_dropped"] = s.bytes_dropped;
  return j;
}

/// Stops `stop` on SIGINT/SIGTERM while `run` runs; returns its result.
template <class Emulator>
auto run_until_interrupted(Emulator& emulator) {
  catch_interrupts();
  std::thread watcher([&] {
    while (!g_interrupted.load()) std::this_thread::sleep_for(std::chrono::milliseconds(20));
    emulator.request_stop();
  });
  const auto summary = emulator.run();
  g_interrupted.store(true);
  watcher.join();
  return summary;
}

/// A network emulator's summary: one JSON object, or "key value" lines
/// (the URI was printed first).
void print_network_summary(const json& j, bool as_json) {
  if (as_json) {
    print_json(j);
    return;
  }
  for (const auto& [key, value] : j.items()) {
    if (key != "uri") std::cout << key << ' ' << value.dump() << '\n';
  }
}

// The options the network emulators share, checked and copied into their
// configuration (Gazepoint's and Pupil's have the same field names).
template <class Config>
void fill_network_emulator(Config& c, const EmulateOptions& o, int default_port,
                           double default_rate_hz) {
  if (o.port < 0 || o.port > 65535) throw InputError("--port: expected 0..65535");
  if (o.seconds < 0) throw InputError("--seconds: must not be negative");
  c.address = {o.host, o.port_given ? o.port : default_port};
  c.rate_hz = o.rate_given ? o.rate : default_rate_hz;
  c.seconds = o.seconds;
  c.faults = tr::FaultPlan::parse(o.faults);
  c.seed = o.seed;
  c.noise_px = o.noise_px;
  c.width_px = o.width;
  c.height_px = o.height;
  if (!o.gaze.empty()) c.gaze = tr::ScriptedGaze::load(o.gaze);
}

// The network emulators add their address, clock jumps and the record counter.
template <class Summary>
json emulator_summary_json(const std::string& uri, const Summary& s) {
  json j = fault_counters_json(s);
  j["uri"] = uri;
  j["clock_jumps"] = s.clock_jumps;
  j["last_counter"] = s.last_counter;
  return j;
}

void run_gazepoint_emulator(const EmulateOptions& o) {
  tr::GazepointEmulatorConfig c;
  fill_network_emulator(c, o, tr::kOpenGazeDefaultPort, 150);
  SteadyClock clock;
  tr::GazepointEmulator emulator(c, clock);
  const tr::HostPort bound{o.host, emulator.port()};
  // With --json stdout holds only the summary: the address goes to stderr.
  (o.json ? std::cerr : std::cout) << "uri gazepoint://" << bound.text() << '\n' << std::flush;
  const tr::GazepointEmulatorSummary s = run_until_interrupted(emulator);
  json j = emulator_summary_json("gazepoint://" + bound.text(), s);
  j.update({{"port", s.port},
            {"connections", s.connections},
            {"calibrations", s.calibrations},
            {"bytes_dropped", s.bytes_dropped}});
  print_network_summary(j, o.json);
}

void run_pupil_emulator(const EmulateOptions& o) {
  tr::PupilEmulatorConfig c;
  fill_network_emulator(c, o, tr::kPupilRemoteDefaultPort, 200);
  c.world_rate_hz = o.world_rate;
  c.surface = o.surface;
  SteadyClock clock;
  tr::PupilEmulator emulator(c, clock);
  const tr::HostPort bound{o.host, emulator.port()};
  (o.json ? std::cerr : std::cout) << "uri pupil://" << bound.text() << '\n' << std::flush;
  const tr::PupilEmulatorSummary s = run_until_interrupted(emulator);
  json j = emulator_summary_json("pupil://" + bound.text(), s);
  j.update({{"port", s.remote_port},
            {"sub_port", s.sub_port},
            {"pub_port", s.pub_port},
            {"messages_sent", s.messages_sent},
            {"messages_truncated", s.messages_truncated},
            {"subscriptions", s.subscriptions},
            {"requests", s.requests},
            {"notifications", s.notifications}});
  print_network_summary(j, o.json);
}

void run_emulate(const EmulateOptions& o) {
  if (o.protocol == "gazepoint") {
    run_gazepoint_emulator(o);
    return;
  }
  if (o.protocol == "pupil") {
    run_pupil_emulator(o);
    return;
  }
  if (o.protocol != "iscan") {
    throw InputError("--protocol: expected iscan, gazepoint or pupil, got '" + o.protocol + "'");
  }
  if (o.link.empty()) throw InputError("--link: the ISCAN emulator needs a symlink path");
  tr::EmulatorConfig c;
  c.link = o.link;
  c.rate_hz = o.rate;
  c.baud = o.baud;
  c.seconds = o.seconds;
  c.faults = tr::FaultPlan::parse(o.faults);
  if (!c.faults.jumps.empty())
    throw InputError("--faults: jump: ISCAN records carry no clock to jump");
  c.sequence_word = o.sequence_word;
  c.word_count = o.words;
  c.seed = o.seed;
  c.noise_px = o.noise_px;
  c.wait_for_start = !o.no_wait;
  if (!o.gaze.empty()) c.gaze = tr::ScriptedGaze::load(o.gaze);
  if (o.seconds < 0) throw InputError("--seconds: must not be negative");
  SteadyClock clock;
  tr::Emulator emulator(c, clock);
  if (!o.json) {
    std::cout << "pty " << emulator.pty_path() << "\nlink " << o.link << '\n' << std::flush;
  }
  const tr::EmulatorSummary s = run_until_interrupted(emulator);
  if (o.json) {
    print_json(emulator_summary_json(s, o.link));
    return;
  }
  std::cout << "records_sent " << s.records_sent << "\nrecords_truncated " << s.records_truncated
            << "\nrecords_stalled " << s.records_stalled << "\nrecords_during_hangup "
            << s.records_during_hangup << "\ngarbage_bytes " << s.garbage_bytes << "\ngarbage_runs "
            << s.garbage_runs << "\nhangups " << s.hangups << "\nbytes_dropped " << s.bytes_dropped
            << '\n';
}

// ---- record ----

struct RecordOptions {
  std::string uri;
  double seconds = 0;
  std::string output;
  std::string calibration;
  std::string store;
  std::string subject = "S01";
  bool json = false;
};

/// Opens (or creates) the store and starts a session for `subject`.
std::pair<std::unique_ptr<store::RecordingStore>, std::int64_t> open_store_session(
    const RecordOptions& o, double rate_hz) {
  std::unique_ptr<store::RecordingStore> db;
  if (std::filesystem::exists(o.store)) {
    db = store::RecordingStore::open(o.store);
  } else {
    store::StudyInfo study;
    study.name = "persuade tracker record";
    study.program_version = std::string(persuade::version());
    db = store::RecordingStore::create(o.store, study);
  }
  try {
    store::SubjectRecord subject;
    subject.code = o.subject;
    db->add_subject(subject);
  } catch (const InputError& e) {
    // A further session of a subject already in the store.
    if (e.message().find("already exists") == std::string::npos) throw;
  }
  store::SessionRecord session;
  session.subject_code = o.subject;
  session.tracker_uri = o.uri;
  session.sampling_rate_hz = rate_hz;
  const std::int64_t id = db->begin_session(session);
  return {std::move(db), id};
}

void run_record(const RecordOptions& o) {
  if (!(o.seconds > 0)) throw InputError("--seconds: must be positive");
  std::optional<tr::QuadraticMap> map;
  std::string calibration_json;
  if (!o.calibration.empty()) {
    calibration_json = read_file(o.calibration);
    map = tr::QuadraticMap::from_json(calibration_json, SourceLocation{o.calibration, {}, {}});
    calibration_json = map->to_json();
  }
  SteadyClock clock;
  tr::TrackerOptions options;
  options.clock = &clock;
  auto tracker = tr::open_tracker(o.uri, options);
  // Without -o and --store the recording goes to stdout (and the summary
  // to stderr).
  const bool to_stdout = o.output.empty() && o.store.empty();
  std::optional<AtomicOutput> output_file;
  if (!o.output.empty()) output_file.emplace(o.output);
  std::ostringstream discard;
  std::ostream& output_stream = output_file ? static_cast<std::ostream&>(output_file->stream())
                                : to_stdout ? std::cout
                                            : discard;
  catch_interrupts();
  // Started first: a network tracker learns its rate in its handshake.
  tracker->start();
  const tr::Capabilities caps = tracker->capabilities();
  std::unique_ptr<store::RecordingStore> db;
  std::int64_t session_id = 0;
  if (!o.store.empty()) std::tie(db, session_id) = open_store_session(o, caps.nominal_rate_hz);
  tr::RecordingHeader header{o.uri, caps.nominal_rate_hz, caps.format, calibration_json};
  tr::TsvRecordingWriter writer(output_stream, header);
  // Every pulled batch to the TSV file and, when given, the store.
  struct Sink final : tr::SampleSink {
    tr::TsvRecordingWriter& writer;
    store::RecordingStore* db;
    std::int64_t session_id;
    std::vector<GazeSample> rows;
    Sink(tr::TsvRecordingWriter& w, store::RecordingStore* d, std::int64_t id)
        : writer(w), db(d), session_id(id) {}
    void on_samples(std::span<const tr::TrackerSample> samples) override {
      rows.clear();
      for (const auto& s : samples) {
        writer.write(s);
        rows.push_back(s.gaze);
      }
      if (db) db->record_samples(session_id, rows);
    }
    void on_message(const Message& m) override {
      writer.write(m);
      if (db) db->record_message(session_id, m);
    }
  } sink(writer, db.get(), session_id);
  tr::Recorder recorder(*tracker, 4096);
  recorder.set_calibration(map);
  const TimeUs started = clock.now_us();
  const TimeUs end = started + static_cast<TimeUs>(std::llround(o.seconds * 1e6));
  std::optional<RunError> failure;
  const auto drain = [&] { recorder.drain(sink); };
  try {
    while (clock.now_us() < end && !g_interrupted.load() && !tracker->finished()) {
      drain();
      clock.sleep_until_us(clock.now_us() + 2'000);
    }
    tracker->stop();
    drain();
  } catch (const RunError& e) {
    // Keep what was recorded, then report the failure.
    failure = e;
    output_stream << "# error\t" << e.what() << '\n';
    if (db)
      db->record_message(session_id,
                         Message{0, clock.now_us(), std::string("tracker_error ") + e.what()});
  }
  tracker->stop();
  const std::int64_t rows = recorder.tally().samples;
  // A run that failed before recording anything leaves no TSV file.
  if (output_file && (rows > 0 || !failure)) output_file->commit();
  if (db) {
    db->end_session(session_id);
    db->close();
  }
  const tr::TrackerStats st = tracker->stats();
  json j{{"output", o.output},
         {"store", o.store},
         {"records", rows},
         {"rate_hz", recorder.tally().host_rate_hz()},
         {"nominal_rate_hz", caps.nominal_rate_hz},
         {"parse_losses", st.parse_losses()},
         {"short_records", st.short_records},
         {"garbage_bytes", st.garbage_bytes},
         {"garbage_runs", st.garbage_runs},
         {"suspected_drops", st.suspected_drops},
         {"sequence_missing", st.sequence_missing},
         {"lost_track", st.track_lost},
         {"reconnects", st.reconnects},
         {"disconnected_s", static_cast<double>(st.disconnected_us) * 1e-6},
         {"queue_overflows", st.queue_overflows},
         {"malformed_records", st.malformed_records},
         {"clock_jumps", st.clock_jumps}};
  if (failure) throw *failure;
  std::ostream& summary = to_stdout ? std::cerr : std::cout;
  if (o.json) {
    summary << j.dump(2) << '\n';
    return;
  }
  for (const auto& [key, value] : j.items()) summary << key << ' ' << value.dump() << '\n';
}

// ---- calibrate ----

struct CalibrateOptions {
  std::string uri;
  std::string display;
  std::uint64_t seed = 1;
  double accept_px = 30;
  int max_attempts = 3;
  std::string dense_offset;
  std::string output;
  bool realtime = false;
  bool json = false;
};

void run_calibrate(const CalibrateOptions& o) {
  if (!text::starts_with_ci(o.uri, "sim:")) {
    throw InputError("calibrate: only sim: trackers can be calibrated headless (got '" + o.uri +
                     "'); real subjects calibrate through 'persuade run'");
  }
  tr::CalibrationConfig config;
  if (!o.display.empty()) config.display = DisplayGeometry::parse(o.display);
  config.validation_seed = o.seed;
  config.accept_px = o.accept_px;
  config.max_attempts = o.max_attempts;
  if (!(o.accept_px > 0)) throw InputError("--accept-px: must be positive");
  if (o.max_attempts < 1) throw InputError("--max-attempts: must be at least 1");
  tr::ScreenPoint offset{};
  if (!o.dense_offset.empty()) {
    const auto v = text::require_doubles(o.dense_offset, 2, "--dense-offset-px");
    offset = {v[0], v[1]};
  }
  ManualClock manual;
  SteadyClock steady;
  Clock& clock = o.realtime ? static_cast<Clock&>(steady) : static_cast<Clock&>(manual);
  const auto eye = std::make_shared<tr::SteerableGaze>(
      tr::ScreenPoint{config.display.width_px / 2.0, config.display.height_px / 2.0});
  tr::TrackerOptions options;
  options.clock = &clock;
  options.sim_gaze = eye;
  auto tracker = tr::open_tracker(o.uri, options);
  config.rate_hz = tracker->capabilities().nominal_rate_hz;
  tracker->start();
  tr::CalibrationSession session(config, tracker.get());
  tr::HeadlessRunOptions run;
  run.aim = [offset](const tr::CalibrationStatus& st) {
    tr::ScreenPoint p = st.target;
    if (st.phase == tr::CalibrationPhase::dense_points) {
      p.x_px += offset.x_px;
      p.y_px += offset.y_px;
    }
    return p;
  };
  tr::run_headless_calibration(session, *tracker, *eye, clock, run);
  tracker->stop();
  const tr::CalibrationResult& r = session.result();
  const std::string result_json = r.to_json(config.display);
  if (!o.output.empty()) write_file_atomically(o.output, result_json + "\n");
  if (o.json) {
    print_json(json::parse(result_json));
  } else {
    std::printf("attempts %d\n", r.attempts);
    std::printf("dense residual mean %.2f px, max %.2f px (%.3f deg)\n", r.mean_residual_px,
                r.max_residual_px, r.max_residual_deg);
    std::printf("%-5s %9s %9s %9s %9s %9s %9s %6s %s\n", "point", "target_x", "target_y", "acc_px",
                "acc_deg", "s2s_deg", "sd_deg", "loss", "ok");
    for (const auto& v : r.validation) {
      std::printf("%-5d %9.1f %9.1f %9.2f %9.3f %9.3f %9.3f %6.3f %s\n", v.index + 1, v.target.x_px,
                  v.target.y_px, v.accuracy_px, v.accuracy_deg, v.rms_s2s_deg, v.sd_deg,
                  v.data_loss, v.passed ? "yes" : "NO");
    }
    std::printf("validation mean %.2f px (%.3f deg), max %.2f px (%.3f deg)\n", r.mean_accuracy_px,
                r.mean_accuracy_deg, r.max_accuracy_px, r.max_accuracy_deg);
    std::printf("%s\n", r.accepted ? "accepted" : ("excluded: " + r.exclusion_reason).c_str());
  }
  if (!r.accepted) throw ExitRequest{1};
}

}  // namespace

void register_tracker_commands(CLI::App& root) {
  auto* group =
      root.add_subcommand("tracker", "Eye tracker: list ports, emulate, record, calibrate");
  group->require_subcommand(1);

  auto* list = group->add_subcommand(
      "list", "List serial ports, USB devices and network trackers on this machine");
  static bool list_json = false;
  static int list_gazepoint_port = tr::kOpenGazeDefaultPort;
  static int list_pupil_port = tr::kPupilRemoteDefaultPort;
  list->add_flag("--json", list_json, "Print one JSON object");
  list->add_option("--gazepoint-port", list_gazepoint_port,
                   "Port to probe for a Gazepoint Open Gaze API server on 127.0.0.1")
      ->capture_default_str();
  list->add_option("--pupil-port", list_pupil_port,
                   "Port to probe for Pupil Capture's Pupil Remote on 127.0.0.1")
      ->capture_default_str();
  list->callback([] { run_list(list_json, list_gazepoint_port, list_pupil_port); });

  static EmulateOptions em;
  auto* emulate = group->add_subcommand(
      "emulate",
      "Run a tracker emulator: ISCAN on a pseudo-terminal, Gazepoint on a TCP port, Pupil Capture "
      "on ZeroMQ sockets");
  emulate->add_option("--protocol", em.protocol, "iscan, gazepoint or pupil")
      ->capture_default_str();
  emulate->add_option("--link", em.link, "iscan: symlink to create, pointing at the pty");
  emulate->add_option("--host", em.host, "gazepoint, pupil: address to listen on (an IP)")
      ->capture_default_str();
  auto* port_option = emulate->add_option(
      "--port", em.port,
      "gazepoint: TCP port (default 4242); pupil: Pupil Remote's port (default 50020); 0: any "
      "free port");
  emulate->add_option("--width", em.width, "gazepoint, pupil: the screen's width, px")
      ->capture_default_str();
  emulate->add_option("--height", em.height, "gazepoint, pupil: the screen's height, px")
      ->capture_default_str();
  emulate
      ->add_option("--world-rate", em.world_rate,
                   "pupil: surfaces messages (world camera frames) per second")
      ->capture_default_str();
  emulate->add_option("--surface", em.surface, "pupil: the surface's name")->capture_default_str();
  auto* rate_option = emulate->add_option(
      "--rate", em.rate, "Records per second (iscan default 60, gazepoint 150, pupil 200)");
  emulate->add_option("--baud", em.baud, "Baud rate (a pty ignores it)")->capture_default_str();
  emulate->add_option("--gaze", em.gaze, "Gaze script TSV (time_ms, x_px, y_px)");
  emulate
      ->add_option("--seconds", em.seconds,
                   "Stream length after the start byte (0 = until stopped)")
      ->capture_default_str();
  emulate->add_option("--faults", em.faults,
                      "garbage=P,truncate=P,stall=DUR@TIME,hangup[=DUR]@TIME,jump=DUR@TIME");
  emulate->add_option("--sequence-word", em.sequence_word,
                      "Word carrying the record counter mod 16384");
  emulate->add_option("--words", em.words, "Words per record (x, y, pupil, then zeros)")
      ->capture_default_str();
  emulate->add_option("--noise-px", em.noise_px, "Eye noise SD per axis, screen px")
      ->capture_default_str();
  emulate->add_option("--seed", em.seed, "Random seed")->capture_default_str();
  emulate->add_flag("--no-wait-start", em.no_wait, "Stream without waiting for the start byte");
  emulate->add_flag("--json", em.json, "Print the summary as one JSON object");
  emulate->callback([rate_option, port_option] {
    em.rate_given = rate_option->count() > 0;
    em.port_given = port_option->count() > 0;
    run_emulate(em);
  });

  static RecordOptions rec;
  auto* record = group->add_subcommand("record", "Record samples from a tracker to TSV");
  record
      ->add_option(
          "uri", rec.uri,
          "Tracker URI (iscan:PATH?..., gazepoint://HOST[:PORT], pupil://HOST[:PORT], sim:..., "
          "replay:FILE)")
      ->required();
  record->add_option("--seconds", rec.seconds, "How long to record")->required();
  record->add_option("-o,--output", rec.output,
                     "Output TSV (without -o and --store: stdout, the summary on stderr)");
  record->add_option("--store", rec.store,
                     "Also write to this recording store (created if missing)");
  record->add_option("--subject", rec.subject, "Subject code in the store")->capture_default_str();
  record->add_option("--calibration", rec.calibration, "Calibration JSON (from tracker calibrate)");
  record->add_flag("--json", rec.json, "Print the summary as one JSON object");
  record->callback([] { run_record(rec); });

  static CalibrateOptions cal;
  auto* calibrate = group->add_subcommand(
      "calibrate", "Run calibration + validation headless against a sim: tracker");
  calibrate->add_option("uri", cal.uri, "sim: tracker URI, e.g. sim:?noise_px=6")->required();
  calibrate->add_option("--display", cal.display, "Display geometry (default: the paper's)");
  calibrate->add_option("--seed", cal.seed, "Validation point seed")->capture_default_str();
  calibrate->add_option("--accept-px", cal.accept_px, "Every validation point within this")
      ->capture_default_str();
  calibrate->add_option("--max-attempts", cal.max_attempts, "Calibrations before exclusion")
      ->capture_default_str();
  calibrate->add_option("--dense-offset-px", cal.dense_offset,
                        "X,Y: the virtual subject looks this far off the 13 dense points");
  calibrate->add_option("-o,--output", cal.output, "Write the result JSON here");
  calibrate->add_flag("--realtime", cal.realtime, "Run on the steady clock instead of instantly");
  calibrate->add_flag("--json", cal.json, "Print the result as one JSON object");
  calibrate->callback([] { run_calibrate(cal); });
}

}  // namespace persuade::app
