#include "persuade/store/store_reader.hpp"

#include <cstring>
#include <fstream>

#include <nlohmann/json.hpp>

#include "persuade/core/error.hpp"
#include "sqlite.hpp"

namespace persuade::store {
namespace fs = std::filesystem;
using detail::Database;
using detail::SqliteFailure;
using detail::Statement;

struct StoreReader::Impl {
  fs::path path;
  Database db;
  StudyInfo study;
  int schema_version = kSchemaVersion;  ///< 1: validation points without BCEA

  // Reads after a successful open can still fail (a store truncated while
  // we read it, I/O errors, a damaged page that still parses as SQLite but
  // holds garbage in a JSON or enum column): report them as the store's
  // problem, naming the file.
  template <class F>
  auto guarded(F&& f) const -> decltype(f()) {
    try {
      return f();
    } catch (const nlohmann::json::exception& e) {
      detail::throw_input(
          path,
          std::string("corrupt recording store (a JSON column does not parse: ") + e.what() + ")");
    } catch (const Error& e) {
      if (!e.location().file.empty()) throw;
      detail::throw_input(path, "corrupt recording store (" + e.message() + ")");
    } catch (const SqliteFailure& failure) {
      const int primary = failure.code & 0xff;
      if (primary == SQLITE_CORRUPT || primary == SQLITE_NOTADB) {
        detail::throw_input(path, "corrupt recording store (" + failure.message + ")");
      }
      detail::throw_run(path, "cannot read recording store (" + failure.message + ")");
    }
  }
};

StoreReader::StoreReader(const fs::path& path, IntegrityCheck check)
    : impl_(std::make_unique<Impl>()) {
  impl_->path = path;
  const auto integrity = check == IntegrityCheck::full    ? detail::Integrity::full
                         : check == IntegrityCheck::quick ? detail::Integrity::quick
                                                          : detail::Integrity::none;
  impl_->db = detail::open_existing_store(path, true, integrity, nullptr);
  impl_->study = impl_->guarded([&] { return detail::read_study(impl_->db); });
  impl_->schema_version = static_cast<int>(impl_->db.query_int("PRAGMA user_version"));
}

StoreReader::~StoreReader() = default;
StoreReader::StoreReader(StoreReader&&) noexcept = default;
StoreReader& StoreReader::operator=(StoreReader&&) noexcept = default;

const fs::path& StoreReader::path() const {
  return impl_->path;
}
const StudyInfo& StoreReader::study() const {
  return impl_->study;
}

namespace {

constexpr const char* kSubjectColumns =
    "SELECT code, status, exclusion_reason, order_index, fields, created_unix_s FROM subject ";

SubjectRecord read_subject(const Statement& s) {
  SubjectRecord r;
  r.code = s.column_text(0);
  r.status = parse_subject_status(s.column_text(1));
  r.exclusion_reason = s.column_text(2);
  r.order_index = s.column_int(3);
  r.fields = detail::decode_fields(s.column_text(4));
  r.created_unix_s = s.column_int(5);
  return r;
}

constexpr const char* kSessionColumns =
    "SELECT id, subject_code, number, tracker_uri, sampling_rate_hz, recorded_eye, "
    "started_unix_ms, ended_unix_ms FROM session ";

SessionRecord read_session(const Statement& s) {
  SessionRecord r;
  r.id = s.column_int(0);
  r.subject_code = s.column_text(1);
  r.number = s.column_int(2);
  r.tracker_uri = s.column_text(3);
  r.sampling_rate_hz = s.column_double(4);
  r.recorded_eye = s.column_text(5);
  r.started_unix_ms = s.column_int(6);
  r.ended_unix_ms = s.column_optional_int(7).value_or(0);
  return r;
}

constexpr const char* kTrialColumns =
    "SELECT id, subject_code, session_id, position, image_set, method, region, filler, image, "
    "stimulus_path, stimulus_sha256, roi_mask_path, roi_mask_sha256, placement_x_px, "
    "placement_y_px, placement_width_px, placement_height_px, onset_device_us, offset_device_us, "
    "attempt, status, dropped_frames FROM trial ";

TrialRecord read_trial(const Statement& s) {
  TrialRecord r;
  r.id = s.column_int(0);
  r.subject_code = s.column_text(1);
  r.session_id = s.column_int(2);
  r.position = static_cast<int>(s.column_int(3));
  r.image_set = s.column_text(4);
  r.method = parse_method(s.column_text(5));
  r.region = s.column_text(6);
  r.filler = s.column_int(7) != 0;
  r.image = s.column_text(8);
  r.stimulus_path = s.column_text(9);
  r.stimulus_sha256 = s.column_text(10);
  r.roi_mask_path = s.column_text(11);
  r.roi_mask_sha256 = s.column_text(12);
  r.placement = ScreenRect{s.column_double(13), s.column_double(14), s.column_double(15),
                           s.column_double(16)};
  r.onset_device_us = s.column_int(17);
  r.offset_device_us = s.column_optional_int(18);
  r.attempt = static_cast<int>(s.column_int(19));
  r.status = parse_trial_status(s.column_text(20));
  r.dropped_frames = s.column_int(21);
  return r;
}

GazeSample read_sample(const Statement& s) {
  GazeSample g;
  g.index = s.column_int(0);
  g.device_time_us = s.column_int(1);
  g.host_time_us = s.column_int(2);
  g.raw_x = s.column_double(3);
  g.raw_y = s.column_double(4);
  g.x_px = s.column_double(5);
  g.y_px = s.column_double(6);
  g.pupil = s.column_double(7);
  g.flags = static_cast<std::uint32_t>(s.column_int(8));
  g.confidence = s.column_double(9);
  return g;
}

// Samples come back in device-time order, which the analysis relies on. A
// damaged time index makes SQLite return rows out of order (it trusts the
// index), so every sample reader checks the order it promises.
class TimeOrder {
 public:
  explicit TimeOrder(std::int64_t session_id) : session_id_(session_id) {}
  void check(TimeUs t, std::int64_t index) {
    if (t < previous_) {
      throw InputError(
          "session " + std::to_string(session_id_) + ": sample " + std::to_string(index) +
          " is out of time order (a damaged index; \"persuade store info --check full\" finds it)");
    }
    previous_ = t;
  }

 private:
  std::int64_t session_id_;
  TimeUs previous_ = INT64_MIN;
};

// Stores older than version 3 have no confidence column: it reads as NULL.
std::string sample_query(int schema_version) {
  return std::string("SELECT idx, device_time_us, host_time_us, raw_x, raw_y, x_px, y_px, pupil, "
                     "flags, ") +
         (schema_version >= 3 ? "confidence" : "NULL") +
         " FROM sample WHERE session_id = ? AND device_time_us >= ? AND device_time_us < ? "
         "ORDER BY device_time_us, idx";
}

}  // namespace

std::vector<SubjectRecord> StoreReader::subjects() const {
  return impl_->guarded([&] {
    Statement s(impl_->db, (std::string(kSubjectColumns) + "ORDER BY rowid").c_str());
    std::vector<SubjectRecord> out;
    while (s.step()) out.push_back(read_subject(s));
    return out;
  });
}

std::optional<SubjectRecord> StoreReader::subject(const std::string& code) const {
  return impl_->guarded([&]() -> std::optional<SubjectRecord> {
    Statement s(impl_->db, (std::string(kSubjectColumns) + "WHERE code = ?").c_str());
    s.bind(1, code);
    if (!s.step()) return std::nullopt;
    return read_subject(s);
  });
}

std::int64_t StoreReader::included_subject_count() const {
  return impl_->guarded([&] {
    return impl_->db.query_int("SELECT count(*) FROM subject WHERE status = 'included'");
  });
}

std::vector<SessionRecord> StoreReader::sessions(const std::string& subject_code) const {
  return impl_->guarded([&] {
    const std::string sql =
        std::string(kSessionColumns) + (subject_code.empty() ? "" : "WHERE subject_code = ? ") +
        "ORDER BY (SELECT rowid FROM subject WHERE code = subject_code), number";
    Statement s(impl_->db, sql.c_str());
    if (!subject_code.empty()) s.bind(1, subject_code);
    std::vector<SessionRecord> out;
    while (s.step()) out.push_back(read_session(s));
    return out;
  });
}

std::optional<SessionRecord> StoreReader::session(std::int64_t session_id) const {
  return impl_->guarded([&]() -> std::optional<SessionRecord> {
    Statement s(impl_->db, (std::string(kSessionColumns) + "WHERE id = ?").c_str());
    s.bind(1, session_id);
    if (!s.step()) return std::nullopt;
    return read_session(s);
  });
}

std::vector<TrialRecord> StoreReader::trial_attempts(const std::string& subject_code) const {
  return impl_->guarded([&] {
    const std::string sql =
        std::string(kTrialColumns) + (subject_code.empty() ? "" : "WHERE subject_code = ? ") +
        "ORDER BY (SELECT rowid FROM subject WHERE code = subject_code), position, attempt";
    Statement s(impl_->db, sql.c_str());
    if (!subject_code.empty()) s.bind(1, subject_code);
    std::vector<TrialRecord> out;
    while (s.step()) out.push_back(read_trial(s));
    return out;
  });
}

std::vector<TrialRecord> StoreReader::complete_trials(bool include_excluded_subjects) const {
  return impl_->guarded([&] {
    // The last complete attempt per (subject, position); one row each.
    std::string sql = std::string(kTrialColumns) +
                      "WHERE status = 'complete' AND attempt = (SELECT max(t2.attempt) FROM trial "
                      "t2 WHERE t2.subject_code = trial.subject_code AND t2.position = "
                      "trial.position AND t2.status = 'complete') ";
    if (!include_excluded_subjects) {
      sql += "AND subject_code IN (SELECT code FROM subject WHERE status = 'included') ";
    }
    sql += "ORDER BY (SELECT rowid FROM subject WHERE code = subject_code), position";
    Statement s(impl_->db, sql.c_str());
    std::vector<TrialRecord> out;
    while (s.step()) out.push_back(read_trial(s));
    return out;
  });
}

std::optional<int> StoreReader::first_unfinished_position(const std::string& subject_code) const {
  return impl_->guarded([&]() -> std::optional<int> {
    Statement s(impl_->db,
                "SELECT position, max(status IN ('complete', 'excluded')) FROM trial WHERE "
                "subject_code = ? GROUP BY position ORDER BY position");
    s.bind(1, subject_code);
    int expected = 1;
    while (s.step()) {
      const int position = static_cast<int>(s.column_int(0));
      if (position > expected) return expected;  // a gap: never begun
      if (s.column_int(1) == 0) return position;
      expected = position + 1;
    }
    return std::nullopt;
  });
}

std::optional<TrialRecord> StoreReader::trial(std::int64_t trial_id) const {
  return impl_->guarded([&]() -> std::optional<TrialRecord> {
    Statement s(impl_->db, (std::string(kTrialColumns) + "WHERE id = ?").c_str());
    s.bind(1, trial_id);
    if (!s.step()) return std::nullopt;
    return read_trial(s);
  });
}

GazeTrace StoreReader::samples(std::int64_t session_id, TimeUs from_us, TimeUs to_us) const {
  return impl_->guarded([&] {
    Statement s(impl_->db, sample_query(impl_->schema_version).c_str());
    s.bind_all(session_id, from_us, to_us);
    GazeTrace trace;
    TimeOrder order(session_id);
    while (s.step()) {
      order.check(s.column_int(1), s.column_int(0));
      const bool valid = (static_cast<std::uint32_t>(s.column_int(8)) & kSampleValid) != 0;
      trace.push_back(s.column_int(1), valid ? s.column_double(5) : kNaN,
                      valid ? s.column_double(6) : kNaN, s.column_double(7), valid);
    }
    return trace;
  });
}

std::vector<GazeSample> StoreReader::raw_samples(std::int64_t session_id, TimeUs from_us,
                                                 TimeUs to_us) const {
  return impl_->guarded([&] {
    Statement s(impl_->db, sample_query(impl_->schema_version).c_str());
    s.bind_all(session_id, from_us, to_us);
    std::vector<GazeSample> out;
    TimeOrder order(session_id);
    while (s.step()) {
      out.push_back(read_sample(s));
      order.check(out.back().device_time_us, out.back().index);
    }
    return out;
  });
}

void StoreReader::for_each_sample(std::int64_t session_id, TimeUs from_us, TimeUs to_us,
                                  const std::function<void(const GazeSample&)>& visit) const {
  impl_->guarded([&] {
    Statement s(impl_->db, sample_query(impl_->schema_version).c_str());
    s.bind_all(session_id, from_us, to_us);
    TimeOrder order(session_id);
    while (s.step()) {
      const GazeSample g = read_sample(s);
      order.check(g.device_time_us, g.index);
      visit(g);
    }
  });
}

GazeTrace StoreReader::trial_samples(const TrialRecord& trial) const {
  return samples(trial.session_id, trial.onset_device_us,
                 trial.offset_device_us.value_or(INT64_MAX));
}

std::int64_t StoreReader::sample_count(std::int64_t session_id) const {
  return impl_->guarded([&] {
    Statement s(impl_->db, "SELECT count(*) FROM sample WHERE session_id = ?");
    s.bind(1, session_id);
    s.step();
    return s.column_int(0);
  });
}

std::vector<MessageRecord> StoreReader::messages(std::int64_t session_id,
                                                 std::optional<std::int64_t> trial_id) const {
  return impl_->guarded([&] {
    std::string sql =
        "SELECT id, session_id, trial_id, device_time_us, host_time_us, text FROM message WHERE "
        "session_id = ? ";
    if (trial_id) sql += "AND trial_id = ? ";
    sql += "ORDER BY device_time_us, id";
    Statement s(impl_->db, sql.c_str());
    s.bind(1, session_id);
    if (trial_id) s.bind(2, *trial_id);
    std::vector<MessageRecord> out;
    while (s.step()) {
      MessageRecord m;
      m.id = s.column_int(0);
      m.session_id = s.column_int(1);
      m.trial_id = s.column_optional_int(2);
      m.message.device_time_us = s.column_int(3);
      m.message.host_time_us = s.column_int(4);
      m.message.text = s.column_text(5);
      out.push_back(std::move(m));
    }
    return out;
  });
}

std::vector<CalibrationRecord> StoreReader::calibrations(std::int64_t session_id) const {
  return impl_->guarded([&] {
    // Stores older than version 3 have no map_json column: it reads as NULL.
    const std::string sql =
        std::string("SELECT id, session_id, device_time_us, model, coefficients_x, "
                    "coefficients_y, mean_residual_px, max_residual_px, ") +
        (impl_->schema_version >= 3 ? "map_json" : "NULL") +
        " FROM calibration WHERE session_id = ? ORDER BY id";
    Statement s(impl_->db, sql.c_str());
    s.bind(1, session_id);
    std::vector<CalibrationRecord> out;
    while (s.step()) {
      CalibrationRecord c;
      c.id = s.column_int(0);
      c.session_id = s.column_int(1);
      c.device_time_us = s.column_int(2);
      c.model = s.column_text(3);
      c.coefficients_x = detail::decode_doubles(s.column_text(4));
      c.coefficients_y = detail::decode_doubles(s.column_text(5));
      c.mean_residual_px = s.column_double(6);
      c.max_residual_px = s.column_double(7);
      if (!s.column_is_null(8)) c.map_json = s.column_text(8);
      out.push_back(std::move(c));
    }
    Statement p(impl_->db,
                "SELECT target_x_px, target_y_px, raw_x, raw_y, fitted_x_px, fitted_y_px, "
                "residual_px, samples_used FROM calibration_point WHERE calibration_id = ? ORDER "
                "BY point_index");
    for (CalibrationRecord& c : out) {
      p.bind(1, c.id);
      while (p.step()) {
        c.points.push_back(CalibrationPoint{
            p.column_double(0), p.column_double(1), p.column_double(2), p.column_double(3),
            p.column_double(4), p.column_double(5), p.column_double(6), p.column_int(7)});
      }
      p.reset();
    }
    return out;
  });
}

std::vector<ValidationRecord> StoreReader::validations(std::int64_t session_id) const {
  return impl_->guarded([&] {
    Statement s(impl_->db,
                "SELECT id, session_id, calibration_id, device_time_us, threshold_px, passed FROM "
                "validation WHERE session_id = ? ORDER BY id");
    s.bind(1, session_id);
    std::vector<ValidationRecord> out;
    while (s.step()) {
      ValidationRecord v;
      v.id = s.column_int(0);
      v.session_id = s.column_int(1);
      v.calibration_id = s.column_optional_int(2);
      v.device_time_us = s.column_int(3);
      v.threshold_px = s.column_double(4);
      v.passed = s.column_int(5) != 0;
      out.push_back(std::move(v));
    }
    // A version-1 store has no BCEA columns: they read as NULL (NaN).
    const std::string bcea = impl_->schema_version >= 2
                                 ? "precision_bcea_px2, precision_bcea_deg2"
                                 : "NULL, NULL";
    const std::string sql =
        "SELECT point_index, attempt, target_x_px, target_y_px, accuracy_px, accuracy_deg, "
        "precision_rms_s2s_px, precision_rms_s2s_deg, precision_sd_px, precision_sd_deg, "
        "data_loss, passed, " +
        bcea + " FROM validation_point WHERE validation_id = ? ORDER BY seq";
    Statement p(impl_->db, sql.c_str());
    for (ValidationRecord& v : out) {
      p.bind(1, v.id);
      while (p.step()) {
        ValidationPoint q;
        q.point_index = static_cast<int>(p.column_int(0));
        q.attempt = static_cast<int>(p.column_int(1));
        q.target_x_px = p.column_double(2);
        q.target_y_px = p.column_double(3);
        q.accuracy_px = p.column_double(4);
        q.accuracy_deg = p.column_double(5);
        q.precision_rms_s2s_px = p.column_double(6);
        q.precision_rms_s2s_deg = p.column_double(7);
        q.precision_sd_px = p.column_double(8);
        q.precision_sd_deg = p.column_double(9);
        q.data_loss = p.column_double(10);
        q.passed = p.column_int(11) != 0;
        q.precision_bcea_px2 = p.column_double(12);
        q.precision_bcea_deg2 = p.column_double(13);
        v.points.push_back(q);
      }
      p.reset();
    }
    return out;
  });
}

bool looks_like_recording_store(const fs::path& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return false;
  std::ifstream in(path, std::ios::binary);
  char head[16] = {};
  in.read(head, sizeof head);
  return in.gcount() == sizeof head && std::memcmp(head, "SQLite format 3", 16) == 0;
}

StoreCounts StoreReader::counts() const {
  return impl_->guarded([&] {
    const Database& db = impl_->db;
    StoreCounts c;
    c.subjects = db.query_int("SELECT count(*) FROM subject");
    c.included_subjects = db.query_int("SELECT count(*) FROM subject WHERE status = 'included'");
    c.sessions = db.query_int("SELECT count(*) FROM session");
    c.trial_attempts = db.query_int("SELECT count(*) FROM trial");
    c.complete_trials = db.query_int(
        "SELECT count(DISTINCT subject_code || char(9) || position) FROM trial WHERE status = "
        "'complete'");
    c.samples = db.query_int("SELECT count(*) FROM sample");
    c.messages = db.query_int("SELECT count(*) FROM message");
    c.calibrations = db.query_int("SELECT count(*) FROM calibration");
    c.validations = db.query_int("SELECT count(*) FROM validation");
    return c;
  });
}

std::string StoreReader::integrity_check() const {
  return impl_->guarded([&] {
    Statement s(impl_->db, "PRAGMA integrity_check");
    std::string report;
    while (s.step()) {
      if (!report.empty()) report += '\n';
      report += s.column_text(0);
    }
    return report;
  });
}

}  // namespace persuade::store
