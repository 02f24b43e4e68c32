#include "sqlite.hpp"

#include <array>
#include <cerrno>
#include <cstring>
#include <fstream>

#include <nlohmann/json.hpp>

#include "persuade/core/error.hpp"

namespace persuade::store::detail {
namespace fs = std::filesystem;

void throw_input(const fs::path& path, const std::string& message) {
  throw InputError(SourceLocation{path.string(), {}, {}}, message);
}

void throw_run(const fs::path& path, const std::string& message) {
  throw RunError(SourceLocation{path.string(), {}, {}}, message);
}

// --- Database --------------------------------------------------------------

Database::Database(const fs::path& path, int flags, const char* vfs) : path_(path) {
  const int rc = sqlite3_open_v2(path.c_str(), &db_, flags, vfs);
  if (rc != SQLITE_OK) {
    SqliteFailure failure{rc, db_ ? sqlite3_errmsg(db_) : sqlite3_errstr(rc)};
    sqlite3_close(db_);
    db_ = nullptr;
    throw failure;
  }
  sqlite3_extended_result_codes(db_, 1);
}

Database::~Database() {
  if (db_) sqlite3_close_v2(db_);
}

Database::Database(Database&& other) noexcept
    : db_(std::exchange(other.db_, nullptr)), path_(std::move(other.path_)) {}

Database& Database::operator=(Database&& other) noexcept {
  if (this != &other) {
    if (db_) sqlite3_close_v2(db_);
    db_ = std::exchange(other.db_, nullptr);
    path_ = std::move(other.path_);
  }
  return *this;
}

void Database::exec(const char* sql) const {
  char* error = nullptr;
  const int rc = sqlite3_exec(db_, sql, nullptr, nullptr, &error);
  if (rc != SQLITE_OK) {
    SqliteFailure failure{rc, error ? error : sqlite3_errstr(rc)};
    sqlite3_free(error);
    throw failure;
  }
}

std::int64_t Database::query_int(const char* sql) const {
  Statement s(*this, sql);
  return s.step() ? s.column_int(0) : 0;
}

std::string Database::query_text(const char* sql) const {
  Statement s(*this, sql);
  return s.step() ? s.column_text(0) : std::string();
}

// --- Statement -------------------------------------------------------------

Statement::Statement(const Database& db, const char* sql) : db_(&db) {
  const int rc = sqlite3_prepare_v2(db.handle(), sql, -1, &stmt_, nullptr);
  if (rc != SQLITE_OK) throw SqliteFailure{rc, db.error_message()};
}

Statement::~Statement() {
  sqlite3_finalize(stmt_);
}

namespace {
void check_bind(const Database& db, int rc) {
  if (rc != SQLITE_OK) throw SqliteFailure{rc, db.error_message()};
}
}  // namespace

Statement& Statement::bind(int i, std::int64_t v) {
  check_bind(*db_, sqlite3_bind_int64(stmt_, i, v));
  return *this;
}

Statement& Statement::bind(int i, double v) {
  if (std::isnan(v)) return bind_null(i);
  check_bind(*db_, sqlite3_bind_double(stmt_, i, v));
  return *this;
}

Statement& Statement::bind(int i, std::string_view v) {
  check_bind(*db_,
             sqlite3_bind_text64(stmt_, i, v.data(), v.size(), SQLITE_TRANSIENT, SQLITE_UTF8));
  return *this;
}

Statement& Statement::bind(int i, std::optional<std::int64_t> v) {
  return v ? bind(i, *v) : bind_null(i);
}

Statement& Statement::bind_null(int i) {
  check_bind(*db_, sqlite3_bind_null(stmt_, i));
  return *this;
}

bool Statement::step() {
  const int rc = sqlite3_step(stmt_);
  if (rc == SQLITE_ROW) return true;
  if (rc == SQLITE_DONE) return false;
  throw SqliteFailure{rc, db_->error_message()};
}

void Statement::run() {
  while (step()) {
  }
  reset();
}

void Statement::reset() {
  sqlite3_reset(stmt_);
  sqlite3_clear_bindings(stmt_);
}

double Statement::column_double(int i) const {
  return column_is_null(i) ? kNaN : sqlite3_column_double(stmt_, i);
}

std::string Statement::column_text(int i) const {
  const auto* text = sqlite3_column_text(stmt_, i);
  if (!text) return {};
  return std::string(reinterpret_cast<const char*>(text),
                     static_cast<std::size_t>(sqlite3_column_bytes(stmt_, i)));
}

std::optional<std::int64_t> Statement::column_optional_int(int i) const {
  if (column_is_null(i)) return std::nullopt;
  return column_int(i);
}

// --- schema ----------------------------------------------------------------

// Sample and message rows carry no foreign keys on purpose: one bad row must
// never make a whole batch of samples fail.
const char* const kSchemaSql = R"sql(
CREATE TABLE study(
  id INTEGER PRIMARY KEY CHECK (id = 1),
  name TEXT NOT NULL,
  protocol_hash TEXT NOT NULL,
  protocol_version TEXT NOT NULL,
  program_version TEXT NOT NULL,
  seeds TEXT NOT NULL,
  created_unix_s INTEGER NOT NULL,
  display TEXT NOT NULL,
  protocol_text TEXT NOT NULL);
CREATE TABLE subject(
  code TEXT PRIMARY KEY,
  status TEXT NOT NULL CHECK (status IN ('included', 'excluded')),
  exclusion_reason TEXT NOT NULL,
  order_index INTEGER NOT NULL,
  fields TEXT NOT NULL,
  created_unix_s INTEGER NOT NULL);
CREATE TABLE session(
  id INTEGER PRIMARY KEY,
  subject_code TEXT NOT NULL REFERENCES subject(code),
  number INTEGER NOT NULL,
  tracker_uri TEXT NOT NULL,
  sampling_rate_hz REAL NOT NULL,
  recorded_eye TEXT NOT NULL,
  started_unix_ms INTEGER NOT NULL,
  ended_unix_ms INTEGER,
  UNIQUE (subject_code, number));
CREATE TABLE calibration(
  id INTEGER PRIMARY KEY,
  session_id INTEGER NOT NULL REFERENCES session(id),
  device_time_us INTEGER NOT NULL,
  model TEXT NOT NULL,
  coefficients_x TEXT NOT NULL,
  coefficients_y TEXT NOT NULL,
  mean_residual_px REAL,
  max_residual_px REAL,
  map_json TEXT);
CREATE TABLE calibration_point(
  calibration_id INTEGER NOT NULL REFERENCES calibration(id),
  point_index INTEGER NOT NULL,
  target_x_px REAL, target_y_px REAL,
  raw_x REAL, raw_y REAL,
  fitted_x_px REAL, fitted_y_px REAL,
  residual_px REAL,
  samples_used INTEGER NOT NULL,
  PRIMARY KEY (calibration_id, point_index)) WITHOUT ROWID;
CREATE TABLE validation(
  id INTEGER PRIMARY KEY,
  session_id INTEGER NOT NULL REFERENCES session(id),
  calibration_id INTEGER REFERENCES calibration(id),
  device_time_us INTEGER NOT NULL,
  threshold_px REAL NOT NULL,
  passed INTEGER NOT NULL);
CREATE TABLE validation_point(
  validation_id INTEGER NOT NULL REFERENCES validation(id),
  seq INTEGER NOT NULL,
  point_index INTEGER NOT NULL,
  attempt INTEGER NOT NULL,
  target_x_px REAL, target_y_px REAL,
  accuracy_px REAL, accuracy_deg REAL,
  precision_rms_s2s_px REAL, precision_rms_s2s_deg REAL,
  precision_sd_px REAL, precision_sd_deg REAL,
  data_loss REAL,
  passed INTEGER NOT NULL,
  precision_bcea_px2 REAL, precision_bcea_deg2 REAL,
  PRIMARY KEY (validation_id, seq)) WITHOUT ROWID;
CREATE TABLE trial(
  id INTEGER PRIMARY KEY,
  subject_code TEXT NOT NULL REFERENCES subject(code),
  session_id INTEGER NOT NULL REFERENCES session(id),
  position INTEGER NOT NULL,
  image_set TEXT NOT NULL,
  method TEXT NOT NULL CHECK (method IN ('original', 'gaussian', 'persuasion')),
  region TEXT NOT NULL,
  filler INTEGER NOT NULL,
  image TEXT NOT NULL,
  stimulus_path TEXT NOT NULL,
  stimulus_sha256 TEXT NOT NULL,
  roi_mask_path TEXT NOT NULL,
  roi_mask_sha256 TEXT NOT NULL,
  placement_x_px REAL NOT NULL,
  placement_y_px REAL NOT NULL,
  placement_width_px REAL NOT NULL,
  placement_height_px REAL NOT NULL,
  onset_device_us INTEGER NOT NULL,
  offset_device_us INTEGER,
  attempt INTEGER NOT NULL,
  status TEXT NOT NULL CHECK (status IN ('incomplete', 'complete', 'excluded')),
  dropped_frames INTEGER NOT NULL,
  UNIQUE (subject_code, position, attempt));
CREATE TABLE sample(
  session_id INTEGER NOT NULL,
  idx INTEGER NOT NULL,
  device_time_us INTEGER NOT NULL,
  host_time_us INTEGER NOT NULL,
  raw_x REAL, raw_y REAL,
  x_px REAL, y_px REAL,
  pupil REAL,
  flags INTEGER NOT NULL,
  confidence REAL,
  PRIMARY KEY (session_id, idx)) WITHOUT ROWID;
CREATE INDEX sample_by_time ON sample(session_id, device_time_us);
CREATE TABLE message(
  id INTEGER PRIMARY KEY,
  session_id INTEGER NOT NULL,
  trial_id INTEGER,
  device_time_us INTEGER NOT NULL,
  host_time_us INTEGER NOT NULL,
  text TEXT NOT NULL);
CREATE INDEX message_by_time ON message(session_id, device_time_us);
)sql";

// --- opening and checking --------------------------------------------------

namespace {

// SQLite's own header string; checking it ourselves gives a clearer message
// than SQLITE_NOTADB and does not depend on the file being long enough.
constexpr std::array<char, 16> kSqliteMagic{'S', 'Q', 'L', 'i', 't', 'e', ' ', 'f',
                                            'o', 'r', 'm', 'a', 't', ' ', '3', '\0'};

void check_file_header(const fs::path& path) {
  std::error_code ec;
  const auto status = fs::status(path, ec);
  if (!fs::exists(status)) {
    throw_input(path, "cannot open recording store (No such file or directory)");
  }
  if (!fs::is_regular_file(status)) {
    throw_input(path, "cannot open recording store (not a regular file)");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw_input(path, std::string("cannot open recording store (") + std::strerror(errno) + ")");
  }
  std::array<char, 16> head{};
  in.read(head.data(), head.size());
  if (in.gcount() == 0) throw_input(path, "not a recording store (empty file)");
  if (in.gcount() < static_cast<std::streamsize>(head.size()) || head != kSqliteMagic) {
    throw_input(path, "not a recording store (file is not an SQLite database)");
  }
}

std::string first_problem(const std::string& report) {
  // integrity_check prefixes multi-database reports with "*** in database main ***".
  std::size_t start = 0;
  while (start < report.size()) {
    const std::size_t end = report.find('\n', start);
    std::string line = report.substr(start, end == std::string::npos ? end : end - start);
    if (!line.empty() && line.rfind("***", 0) != 0) return line;
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return report;
}

std::string run_check(const Database& db, Integrity check) {
  Statement s(db, check == Integrity::full ? "PRAGMA integrity_check" : "PRAGMA quick_check");
  std::string report;
  while (s.step()) {
    if (!report.empty()) report += '\n';
    report += s.column_text(0);
  }
  return report;
}

// Version 2 added the BCEA of each validation point, version 3 the
// tracker's confidence of each sample and the calibration map's own JSON
// (NULL in older rows). One transaction
// takes a store from its version to the current one.
void migrate_to_current(Database& db, std::int64_t from_version) {
  db.exec("BEGIN IMMEDIATE");
  if (from_version < 2) {
    db.exec("ALTER TABLE validation_point ADD COLUMN precision_bcea_px2 REAL");
    db.exec("ALTER TABLE validation_point ADD COLUMN precision_bcea_deg2 REAL");
  }
  if (from_version < 3) {
    db.exec("ALTER TABLE sample ADD COLUMN confidence REAL");
    db.exec("ALTER TABLE calibration ADD COLUMN map_json TEXT");
  }
  db.exec(("PRAGMA user_version = " + std::to_string(kSchemaVersion)).c_str());
  db.exec("COMMIT");
}

}  // namespace

Database open_existing_store(const fs::path& path, bool read_only, Integrity check,
                             const char* vfs) {
  check_file_header(path);
  const int flags = read_only ? SQLITE_OPEN_READONLY : SQLITE_OPEN_READWRITE;
  try {
    Database db(path, flags, vfs);
    sqlite3_busy_timeout(db.handle(), 5000);
    const std::int64_t version = db.query_int("PRAGMA user_version");
    if (check != Integrity::none) {
      const std::string report = run_check(db, check);
      if (report != "ok")
        throw_input(path, "corrupt recording store (" + first_problem(report) + ")");
    }
    if (version == 0) {
      throw_input(path, "not a persuade recording store (schema version 0)");
    }
    const bool older = version >= 1 && version < kSchemaVersion;
    if (older && !read_only) {
      migrate_to_current(db, version);
    } else if (older) {
      // Read as is: the reader asks for the newer columns only when they
      // exist (validation points then have no BCEA, samples no confidence).
    } else if (version != kSchemaVersion) {
      throw_input(path, "store schema version " + std::to_string(version) +
                            " is not supported (this program reads version " +
                            std::to_string(kSchemaVersion) + ")");
    }
    if (db.query_int(
            "SELECT count(*) FROM sqlite_master WHERE type = 'table' AND name = 'study'") == 0 ||
        db.query_int("SELECT count(*) FROM study") != 1) {
      throw_input(path, "not a persuade recording store (no study record)");
    }
    return db;
  } catch (const SqliteFailure& f) {
    const int primary = f.code & 0xff;
    if (primary == SQLITE_NOTADB) {
      throw_input(path, "not a recording store (file is not an SQLite database)");
    }
    if (primary == SQLITE_CORRUPT) throw_input(path, "corrupt recording store (" + f.message + ")");
    if (primary == SQLITE_CANTOPEN || primary == SQLITE_PERM || primary == SQLITE_READONLY) {
      throw_input(path, "cannot open recording store (" + f.message + ")");
    }
    throw_run(path, "cannot read recording store (" + f.message + ")");
  }
}

StudyInfo read_study(const Database& db) {
  Statement s(db,
              "SELECT name, protocol_hash, protocol_version, program_version, seeds, "
              "created_unix_s, display, protocol_text FROM study WHERE id = 1");
  if (!s.step()) throw_input(db.path(), "not a persuade recording store (no study record)");
  StudyInfo study;
  study.name = s.column_text(0);
  study.protocol_hash = s.column_text(1);
  study.protocol_version = s.column_text(2);
  study.program_version = s.column_text(3);
  try {
    study.seeds = decode_seeds(s.column_text(4));
    study.display = DisplayGeometry::parse(s.column_text(6));
  } catch (const std::exception& e) {
    throw_input(db.path(), std::string("corrupt recording store (study record: ") + e.what() + ")");
  }
  study.created_unix_s = s.column_int(5);
  study.protocol_text = s.column_text(7);
  return study;
}

// --- column codecs ---------------------------------------------------------

std::string encode_doubles(const std::vector<double>& values) {
  nlohmann::json array = nlohmann::json::array();
  for (double v : values) {
    if (std::isfinite(v)) {
      array.push_back(v);
    } else {
      array.push_back(nullptr);
    }
  }
  return array.dump();
}

std::vector<double> decode_doubles(const std::string& text) {
  std::vector<double> values;
  const nlohmann::json array = nlohmann::json::parse(text);
  for (const auto& v : array) {
    values.push_back(v.is_null() ? kNaN : v.get<double>());
  }
  return values;
}

std::string encode_seeds(const std::map<std::string, std::uint64_t>& seeds) {
  nlohmann::json object = nlohmann::json::object();
  for (const auto& [name, value] : seeds) object[name] = value;
  return object.dump();
}

std::map<std::string, std::uint64_t> decode_seeds(const std::string& text) {
  std::map<std::string, std::uint64_t> seeds;
  const nlohmann::json object = nlohmann::json::parse(text);
  for (auto it = object.begin(); it != object.end(); ++it)
    seeds[it.key()] = it->get<std::uint64_t>();
  return seeds;
}

std::string encode_fields(const std::map<std::string, std::string>& fields) {
  nlohmann::json object = nlohmann::json::object();
  for (const auto& [name, value] : fields) object[name] = value;
  return object.dump();
}

std::map<std::string, std::string> decode_fields(const std::string& text) {
  std::map<std::string, std::string> fields;
  const nlohmann::json object = nlohmann::json::parse(text);
  for (auto it = object.begin(); it != object.end(); ++it)
    fields[it.key()] = it->get<std::string>();
  return fields;
}

}  // namespace persuade::store::detail
