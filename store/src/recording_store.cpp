#include "persuade/store/recording_store.hpp"

#include <unistd.h>

#include <chrono>
#include <condition_variable>
#include <cstdlib>
#include <functional>
#include <future>
#include <mutex>
#include <thread>
#include <vector>

#include "persuade/core/error.hpp"
#include "persuade/store/fault_injection.hpp"
#include "persuade/store/store_reader.hpp"
#include "persuade/core/text.hpp"
#include "persuade/core/version.hpp"
#include "sqlite.hpp"

namespace persuade::store {
namespace fs = std::filesystem;
using detail::Database;
using detail::SqliteFailure;
using detail::Statement;

namespace {

using SteadyTime = std::chrono::steady_clock::time_point;

std::int64_t unix_now_s() {
  return std::chrono::duration_cast<std::chrono::seconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

std::int64_t unix_now_ms() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

// Errors that mean the file or the disk is failing, not that one request was
// wrong: they end the store's writing life.
bool is_storage_failure(int code) {
  switch (code & 0xff) {
    case SQLITE_FULL:
    case SQLITE_IOERR:
    case SQLITE_CORRUPT:
    case SQLITE_NOMEM:
    case SQLITE_CANTOPEN:
    case SQLITE_READONLY:
    case SQLITE_PROTOCOL:
    case SQLITE_NOTADB:
    case SQLITE_BUSY:
    case SQLITE_LOCKED:
    case SQLITE_PERM:
      return true;
    default:
      return false;
  }
}

void validate_subject_code(const fs::path& path, const std::string& code) {
  const bool ok = !code.empty() && code.size() <= 64 &&
                  code.find_first_not_of(
                      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz"
                      "0123456789-_") == std::string::npos;
  if (!ok) {
    detail::throw_input(path, "subject code '" + code +
                                  "' must be 1 to 64 letters, digits, '-' or '_' (a pseudonym)");
  }
}

const char* choose_vfs(const StoreOptions& options, std::string& storage) {
  if (!options.vfs.empty()) {
    if (options.vfs == fault::kFaultyVfsName) fault::register_faulty_vfs();
    storage = options.vfs;
    return storage.c_str();
  }
  if (const char* limit = std::getenv(fault::kWriteLimitEnv); limit && *limit) {
    const auto bytes = text::parse_int(limit);
    if (!bytes) {
      throw InputError(std::string(fault::kWriteLimitEnv) + ": expected a number of bytes, got '" +
                       limit + "'");
    }
    fault::register_faulty_vfs();
    fault::set_write_limit(*bytes);
    storage = fault::kFaultyVfsName;
    return storage.c_str();
  }
  return nullptr;
}

void configure_writer(const Database& db, Durability durability) {
  // WAL: readers never block the writer and a crash leaves committed
  // transactions intact. synchronous=FULL: every commit (10-20 per second)
  // syncs the WAL, so the 100 ms bound also holds across power loss, not only
  // a killed process; the fsync happens on the writer thread only.
  if (db.query_text("PRAGMA journal_mode = WAL") != "wal") {
    detail::throw_run(db.path(),
                      "cannot switch the store to WAL mode (file system without "
                      "shared memory support?)");
  }
  db.exec(durability == Durability::full ? "PRAGMA synchronous = FULL"
                                         : "PRAGMA synchronous = NORMAL");
  db.exec("PRAGMA foreign_keys = ON");
  sqlite3_busy_timeout(db.handle(), 5000);
}

struct QueuedSample {
  std::int64_t session_id;
  GazeSample sample;
};

struct QueuedMessage {
  std::int64_t session_id;
  std::optional<std::int64_t> trial_id;
  Message message;
};

struct Task {
  std::function<void(const Database&)> body;
  std::promise<void> done;
  std::exception_ptr error;
};

}  // namespace

struct RecordingStore::Impl {
  fs::path path;
  StudyInfo study;
  StoreOptions options;
  std::string vfs_name;
  Database db;  // owned by the writer thread once it runs

  mutable std::mutex mutex;
  std::condition_variable wake;
  std::vector<QueuedSample> samples;
  std::vector<QueuedMessage> messages;
  std::vector<std::shared_ptr<Task>> tasks;
  bool stopping = false;
  bool closed = false;
  std::string failure;  // first storage failure, "" while healthy
  std::atomic<bool> has_failed{false};
  std::atomic<std::int64_t> dropped{0};
  WriterStats stats;  // under mutex
  std::thread writer;

  std::unique_ptr<Statement> insert_sample;
  std::unique_ptr<Statement> insert_message;

  void start() {
    insert_sample = std::make_unique<Statement>(
        db,
        "INSERT OR IGNORE INTO sample(session_id, idx, device_time_us, host_time_us, raw_x, raw_y, "
        "x_px, y_px, pupil, flags, confidence) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
    insert_message = std::make_unique<Statement>(
        db,
        "INSERT INTO message(session_id, trial_id, device_time_us, host_time_us, text) "
        "VALUES (?, ?, ?, ?, ?)");
    writer = std::thread([this] { writer_loop(); });
  }

  RunError failure_error() const {
    return RunError(SourceLocation{path.string(), {}, {}},
                    "cannot write recording store (" + failure +
                        "); everything committed before the failure is kept");
  }

  // Runs `body` on the writer thread inside the next transaction and waits
  // until that transaction is committed.
  void run(std::function<void(const Database&)> body) {
    auto task = std::make_shared<Task>();
    task->body = std::move(body);
    auto done = task->done.get_future();
    {
      std::lock_guard lock(mutex);
      if (!failure.empty()) throw failure_error();
      if (stopping) {
        throw RunError(SourceLocation{path.string(), {}, {}}, "recording store is closed");
      }
      tasks.push_back(task);
    }
    wake.notify_one();
    done.get();
  }

  bool accept_streamed(std::size_t n) {
    if (has_failed.load(std::memory_order_relaxed) || stopping ||
        samples.size() + messages.size() + n > options.queue_capacity) {
      dropped.fetch_add(static_cast<std::int64_t>(n), std::memory_order_relaxed);
      return false;
    }
    return true;
  }

  void writer_loop() {
    const auto interval = std::chrono::milliseconds(std::max(1, options.commit_interval_ms));
    std::vector<QueuedSample> batch_samples;
    std::vector<QueuedMessage> batch_messages;
    std::vector<std::shared_ptr<Task>> batch_tasks;
    SteadyTime last_commit = std::chrono::steady_clock::now();
    for (;;) {
      bool stop = false;
      {
        std::unique_lock lock(mutex);
        wake.wait_until(lock, last_commit + interval, [&] { return stopping || !tasks.empty(); });
        batch_samples.swap(samples);
        batch_messages.swap(messages);
        batch_tasks.swap(tasks);
        stop = stopping;
      }
      last_commit = std::chrono::steady_clock::now();
      if (!batch_samples.empty() || !batch_messages.empty() || !batch_tasks.empty()) {
        write_batch(batch_samples, batch_messages, batch_tasks);
      }
      batch_samples.clear();
      batch_messages.clear();
      batch_tasks.clear();
      if (stop) break;
    }
  }

  void write_batch(const std::vector<QueuedSample>& batch_samples,
                   const std::vector<QueuedMessage>& batch_messages,
                   const std::vector<std::shared_ptr<Task>>& batch_tasks) {
    // Count what is lost before waking the waiting callers, so that what
    // they read in stats() is already final.
    if (has_failed.load()) {
      dropped.fetch_add(static_cast<std::int64_t>(batch_samples.size() + batch_messages.size()));
      fail_tasks(batch_tasks);
      return;
    }
    const auto started = std::chrono::steady_clock::now();
    try {
      db.exec("BEGIN IMMEDIATE");
      for (const auto& q : batch_samples) write_sample(q);
      for (const auto& q : batch_messages) write_message(q);
      for (const auto& task : batch_tasks) run_task(*task);
      db.exec("COMMIT");
    } catch (const SqliteFailure& f) {
      if (!sqlite3_get_autocommit(db.handle())) {
        try {
          db.exec("ROLLBACK");
        } catch (const SqliteFailure&) {
          // The connection is unusable either way; the failure below says why.
        }
      }
      {
        std::lock_guard lock(mutex);
        failure = f.message;
        has_failed.store(true);
      }
      dropped.fetch_add(static_cast<std::int64_t>(batch_samples.size() + batch_messages.size()));
      fail_tasks(batch_tasks);
      return;
    }
    const double elapsed_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - started)
            .count();
    {
      std::lock_guard lock(mutex);
      stats.samples_committed += static_cast<std::int64_t>(batch_samples.size());
      stats.messages_committed += static_cast<std::int64_t>(batch_messages.size());
      stats.transactions += 1;
      stats.max_batch = std::max<std::int64_t>(
          stats.max_batch, static_cast<std::int64_t>(batch_samples.size() + batch_messages.size()));
      stats.max_commit_ms = std::max(stats.max_commit_ms, elapsed_ms);
    }
    for (const auto& task : batch_tasks) {
      if (task->error) {
        task->done.set_exception(task->error);
      } else {
        task->done.set_value();
      }
    }
  }

  void write_sample(const QueuedSample& q) {
    const GazeSample& s = q.sample;
    insert_sample->bind(1, q.session_id)
        .bind(2, s.index)
        .bind(3, s.device_time_us)
        .bind(4, s.host_time_us)
        .bind(5, s.raw_x)
        .bind(6, s.raw_y)
        .bind(7, s.x_px)
        .bind(8, s.y_px)
        .bind(9, s.pupil)
        .bind(10, static_cast<std::int64_t>(s.flags))
        .bind(11, s.confidence);
    insert_sample->run();
  }

  void write_message(const QueuedMessage& q) {
    insert_message->bind(1, q.session_id)
        .bind(2, q.trial_id)
        .bind(3, q.message.device_time_us)
        .bind(4, q.message.host_time_us)
        .bind(5, q.message.text);
    insert_message->run();
  }

  // One request inside the batch's transaction, in a savepoint so that a
  // rejected request (duplicate subject, ...) undoes only itself.
  void run_task(Task& task) {
    db.exec("SAVEPOINT request");
    try {
      task.body(db);
      db.exec("RELEASE request");
    } catch (const SqliteFailure& f) {
      if (is_storage_failure(f.code)) throw;
      db.exec("ROLLBACK TO request");
      db.exec("RELEASE request");
      task.error = std::make_exception_ptr(InputError(SourceLocation{path.string(), {}, {}},
                                                      "rejected by the store (" + f.message + ")"));
    } catch (...) {
      db.exec("ROLLBACK TO request");
      db.exec("RELEASE request");
      task.error = std::current_exception();
    }
  }

  void fail_tasks(const std::vector<std::shared_ptr<Task>>& batch_tasks) {
    const RunError error = failure_error();
    for (const auto& task : batch_tasks) task->done.set_exception(std::make_exception_ptr(error));
  }

  void stop_writer() {
    {
      std::lock_guard lock(mutex);
      if (closed) return;
      stopping = true;
      closed = true;
    }
    wake.notify_one();
    if (writer.joinable()) writer.join();
    insert_sample.reset();
    insert_message.reset();
    // A closed store rests in rollback-journal mode: read-only openers
    // (exports, the analysis) then need no -wal/-shm files beside it. This
    // needs exclusive access; with a reader attached it fails and the file
    // simply stays in WAL mode, which is equally safe.
    if (!has_failed.load() && db.handle()) {
      sqlite3_busy_timeout(db.handle(), 0);  // a reader attached: give up at once
      try {
        db.exec("PRAGMA journal_mode = DELETE");
      } catch (const SqliteFailure&) {
      }
    }
    db = Database();
  }
};

// --- opening ---------------------------------------------------------------

RecordingStore::RecordingStore(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

RecordingStore::~RecordingStore() {
  if (impl_) impl_->stop_writer();
}

namespace {

void create_schema(const fs::path& temp, const StudyInfo& study) {
  Database db(temp, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr);
  db.exec("BEGIN");
  db.exec(detail::kSchemaSql);
  Statement insert(
      db,
      "INSERT INTO study(id, name, protocol_hash, protocol_version, program_version, "
      "seeds, created_unix_s, display, protocol_text) VALUES (1, ?, ?, ?, ?, ?, ?, ?, ?)");
  insert.bind_all(study.name, study.protocol_hash, study.protocol_version, study.program_version,
                  detail::encode_seeds(study.seeds), study.created_unix_s,
                  study.display.to_string(), study.protocol_text);
  insert.run();
  db.exec(("PRAGMA user_version = " + std::to_string(kSchemaVersion)).c_str());
  db.exec("COMMIT");
}

}  // namespace

std::unique_ptr<RecordingStore> RecordingStore::create(const fs::path& path, StudyInfo study,
                                                       StoreOptions options) {
  std::error_code ec;
  if (fs::exists(path, ec)) detail::throw_input(path, "recording store already exists");
  const fs::path dir = path.has_parent_path() ? path.parent_path() : fs::path(".");
  if (!fs::is_directory(dir, ec)) {
    detail::throw_input(path, "cannot create recording store (No such file or directory)");
  }
  if (study.created_unix_s == 0) study.created_unix_s = unix_now_s();
  if (study.program_version.empty()) study.program_version = std::string(persuade::version());
  // Build the file under a temporary name and rename it into place, so a
  // crash during creation never leaves a half-made store under the real name.
  fs::path temp = path;
  temp += ".creating-" + std::to_string(::getpid());
  try {
    create_schema(temp, study);
  } catch (const SqliteFailure& f) {
    fs::remove(temp, ec);
    detail::throw_run(path, "cannot create recording store (" + f.message + ")");
  }
  fs::rename(temp, path, ec);
  if (ec) {
    fs::remove(temp, ec);
    detail::throw_run(path, "cannot create recording store (" + ec.message() + ")");
  }
  return open(path, std::move(options));
}

std::unique_ptr<RecordingStore> RecordingStore::open(const fs::path& path, StoreOptions options) {
  auto impl = std::make_unique<Impl>();
  impl->path = path;
  impl->options = std::move(options);
  const char* vfs = choose_vfs(impl->options, impl->vfs_name);
  impl->db = detail::open_existing_store(path, false, detail::Integrity::quick, vfs);
  try {
    configure_writer(impl->db, impl->options.durability);
    impl->study = detail::read_study(impl->db);
    impl->start();
  } catch (const SqliteFailure& f) {
    detail::throw_run(path, "cannot open recording store for writing (" + f.message + ")");
  }
  return std::unique_ptr<RecordingStore>(new RecordingStore(std::move(impl)));
}

std::unique_ptr<RecordingStore> RecordingStore::open_or_create(const fs::path& path,
                                                               StudyInfo study,
                                                               StoreOptions options) {
  std::error_code ec;
  if (!fs::exists(path, ec)) return create(path, std::move(study), std::move(options));
  {
    // Compare through a read-only connection so a mismatching store is not
    // touched at all.
    const StoreReader reader(path, IntegrityCheck::quick);
    const StudyInfo& stored = reader.study();
    if (stored.protocol_hash != study.protocol_hash ||
        stored.protocol_version != study.protocol_version) {
      detail::throw_input(
          path, "store was recorded with protocol version " + stored.protocol_version + " (hash " +
                    stored.protocol_hash.substr(0, 12) + "), the protocol is version " +
                    study.protocol_version + " (hash " + study.protocol_hash.substr(0, 12) + ")");
    }
  }
  return open(path, std::move(options));
}

// --- accessors ---------------------------------------------------------------

const fs::path& RecordingStore::path() const {
  return impl_->path;
}
const StudyInfo& RecordingStore::study() const {
  return impl_->study;
}
bool RecordingStore::failed() const {
  return impl_->has_failed.load();
}

WriterStats RecordingStore::stats() const {
  std::lock_guard lock(impl_->mutex);
  WriterStats s = impl_->stats;
  s.dropped = impl_->dropped.load();
  return s;
}

// --- metadata ----------------------------------------------------------------

namespace {

bool exists(const Database& db, const char* sql, const std::string& key) {
  Statement s(db, sql);
  s.bind(1, key);
  return s.step();
}

bool exists(const Database& db, const char* sql, std::int64_t key) {
  Statement s(db, sql);
  s.bind(1, key);
  return s.step();
}

void require_subject(const Database& db, const std::string& code) {
  if (!exists(db, "SELECT 1 FROM subject WHERE code = ?", code)) {
    detail::throw_input(db.path(), "subject '" + code + "' does not exist");
  }
}

void require_session(const Database& db, std::int64_t id) {
  if (!exists(db, "SELECT 1 FROM session WHERE id = ?", id)) {
    detail::throw_input(db.path(), "session " + std::to_string(id) + " does not exist");
  }
}

}  // namespace

void RecordingStore::add_subject(const SubjectRecord& subject) {
  validate_subject_code(impl_->path, subject.code);
  impl_->run([&](const Database& db) {
    if (exists(db, "SELECT 1 FROM subject WHERE code = ?", subject.code)) {
      detail::throw_input(db.path(), "subject '" + subject.code + "' already exists");
    }
    Statement s(db,
                "INSERT INTO subject(code, status, exclusion_reason, order_index, fields, "
                "created_unix_s) VALUES (?, ?, ?, ?, ?, ?)");
    s.bind_all(subject.code, to_string(subject.status), subject.exclusion_reason,
               subject.order_index, detail::encode_fields(subject.fields),
               subject.created_unix_s != 0 ? subject.created_unix_s : unix_now_s());
    s.run();
  });
}

void RecordingStore::set_subject_status(const std::string& code, SubjectStatus status,
                                        const std::string& reason) {
  impl_->run([&](const Database& db) {
    require_subject(db, code);
    Statement s(db, "UPDATE subject SET status = ?, exclusion_reason = ? WHERE code = ?");
    s.bind_all(to_string(status), reason, code);
    s.run();
  });
}

std::int64_t RecordingStore::begin_session(SessionRecord session) {
  std::int64_t id = 0;
  impl_->run([&](const Database& db) {
    require_subject(db, session.subject_code);
    if (session.number == 0) {
      Statement next(db, "SELECT coalesce(max(number), 0) + 1 FROM session WHERE subject_code = ?");
      next.bind(1, session.subject_code);
      next.step();
      session.number = next.column_int(0);
    }
    Statement s(db,
                "INSERT INTO session(subject_code, number, tracker_uri, sampling_rate_hz, "
                "recorded_eye, started_unix_ms, ended_unix_ms) VALUES (?, ?, ?, ?, ?, ?, ?)");
    s.bind_all(session.subject_code, session.number, session.tracker_uri, session.sampling_rate_hz,
               session.recorded_eye,
               session.started_unix_ms != 0 ? session.started_unix_ms : unix_now_ms(),
               session.ended_unix_ms != 0 ? std::optional<std::int64_t>(session.ended_unix_ms)
                                          : std::nullopt);
    s.run();
    id = db.last_insert_id();
  });
  return id;
}

void RecordingStore::end_session(std::int64_t session_id) {
  impl_->run([&](const Database& db) {
    require_session(db, session_id);
    Statement s(db, "UPDATE session SET ended_unix_ms = ? WHERE id = ?");
    s.bind_all(unix_now_ms(), session_id);
    s.run();
  });
}

std::int64_t RecordingStore::add_calibration(const CalibrationRecord& c) {
  std::int64_t id = 0;
  impl_->run([&](const Database& db) {
    require_session(db, c.session_id);
    Statement s(db,
                "INSERT INTO calibration(session_id, device_time_us, model, coefficients_x, "
                "coefficients_y, mean_residual_px, max_residual_px, map_json) "
                "VALUES (?, ?, ?, ?, ?, ?, ?, ?)");
    s.bind_all(c.session_id, c.device_time_us, c.model, detail::encode_doubles(c.coefficients_x),
               detail::encode_doubles(c.coefficients_y), c.mean_residual_px, c.max_residual_px);
    if (c.map_json.empty()) {
      s.bind_null(8);
    } else {
      s.bind(8, std::string_view(c.map_json));
    }
    s.run();
    id = db.last_insert_id();
    Statement p(db,
                "INSERT INTO calibration_point(calibration_id, point_index, target_x_px, "
                "target_y_px, raw_x, raw_y, fitted_x_px, fitted_y_px, residual_px, samples_used) "
                "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
    for (std::size_t i = 0; i < c.points.size(); ++i) {
      const CalibrationPoint& q = c.points[i];
      p.bind_all(id, static_cast<std::int64_t>(i), q.target_x_px, q.target_y_px, q.raw_x, q.raw_y,
                 q.fitted_x_px, q.fitted_y_px, q.residual_px, q.samples_used);
      p.run();
    }
  });
  return id;
}

std::int64_t RecordingStore::add_validation(const ValidationRecord& v) {
  std::int64_t id = 0;
  impl_->run([&](const Database& db) {
    require_session(db, v.session_id);
    Statement s(db,
                "INSERT INTO validation(session_id, calibration_id, device_time_us, threshold_px, "
                "passed) VALUES (?, ?, ?, ?, ?)");
    s.bind_all(v.session_id, v.calibration_id, v.device_time_us, v.threshold_px, v.passed);
    s.run();
    id = db.last_insert_id();
    Statement p(db,
                "INSERT INTO validation_point(validation_id, seq, point_index, attempt, "
                "target_x_px, target_y_px, accuracy_px, accuracy_deg, precision_rms_s2s_px, "
                "precision_rms_s2s_deg, precision_sd_px, precision_sd_deg, data_loss, passed, "
                "precision_bcea_px2, precision_bcea_deg2) "
                "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
    for (std::size_t i = 0; i < v.points.size(); ++i) {
      const ValidationPoint& q = v.points[i];
      p.bind_all(id, static_cast<std::int64_t>(i), q.point_index, q.attempt, q.target_x_px,
                 q.target_y_px, q.accuracy_px, q.accuracy_deg, q.precision_rms_s2s_px,
                 q.precision_rms_s2s_deg, q.precision_sd_px, q.precision_sd_deg, q.data_loss,
                 q.passed, q.precision_bcea_px2, q.precision_bcea_deg2);
      p.run();
    }
  });
  return id;
}

std::int64_t RecordingStore::begin_trial(TrialRecord t) {
  std::int64_t id = 0;
  impl_->run([&](const Database& db) {
    require_subject(db, t.subject_code);
    require_session(db, t.session_id);
    if (t.attempt == 0) {
      Statement next(db,
                     "SELECT coalesce(max(attempt), 0) + 1 FROM trial WHERE subject_code = ? AND "
                     "position = ?");
      next.bind_all(t.subject_code, t.position);
      next.step();
      t.attempt = static_cast<int>(next.column_int(0));
    }
    Statement s(db,
                "INSERT INTO trial(subject_code, session_id, position, image_set, method, region, "
                "filler, image, stimulus_path, stimulus_sha256, roi_mask_path, roi_mask_sha256, "
                "placement_x_px, placement_y_px, placement_width_px, placement_height_px, "
                "onset_device_us, offset_device_us, attempt, status, dropped_frames) VALUES "
                "(?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
    s.bind_all(t.subject_code, t.session_id, t.position, t.image_set, to_string(t.method), t.region,
               t.filler, t.image, t.stimulus_path, t.stimulus_sha256, t.roi_mask_path,
               t.roi_mask_sha256, t.placement.x_px, t.placement.y_px, t.placement.width_px,
               t.placement.height_px, t.onset_device_us, t.offset_device_us, t.attempt,
               to_string(t.status), t.dropped_frames);
    s.run();
    id = db.last_insert_id();
  });
  return id;
}

void RecordingStore::finish_trial(std::int64_t trial_id, TimeUs offset_device_us,
                                  TrialStatus status, std::int64_t dropped_frames,
                                  std::optional<TimeUs> onset_device_us) {
  impl_->run([&](const Database& db) {
    Statement s(db,
                "UPDATE trial SET offset_device_us = ?, status = ?, dropped_frames = ?, "
                "onset_device_us = CASE WHEN ? THEN ? ELSE onset_device_us END WHERE id = ?");
    s.bind_all(offset_device_us, to_string(status), dropped_frames,
               std::int64_t{onset_device_us.has_value() ? 1 : 0}, onset_device_us.value_or(0),
               trial_id);
    s.run();
    if (db.changes() == 0) {
      detail::throw_input(db.path(), "trial " + std::to_string(trial_id) + " does not exist");
    }
  });
}

void RecordingStore::set_trial_status(std::int64_t trial_id, TrialStatus status) {
  impl_->run([&](const Database& db) {
    Statement s(db, "UPDATE trial SET status = ? WHERE id = ?");
    s.bind_all(to_string(status), trial_id);
    s.run();
    if (db.changes() == 0) {
      detail::throw_input(db.path(), "trial " + std::to_string(trial_id) + " does not exist");
    }
  });
}

// --- streaming -----------------------------------------------------------------

void RecordingStore::record_sample(std::int64_t session_id, const GazeSample& sample) {
  std::lock_guard lock(impl_->mutex);
  if (impl_->accept_streamed(1)) impl_->samples.push_back({session_id, sample});
}

void RecordingStore::record_samples(std::int64_t session_id, std::span<const GazeSample> samples) {
  std::lock_guard lock(impl_->mutex);
  if (!impl_->accept_streamed(samples.size())) return;
  for (const GazeSample& s : samples) impl_->samples.push_back({session_id, s});
}

void RecordingStore::record_message(std::int64_t session_id, const Message& message,
                                    std::optional<std::int64_t> trial_id) {
  std::lock_guard lock(impl_->mutex);
  if (impl_->accept_streamed(1)) impl_->messages.push_back({session_id, trial_id, message});
}

void RecordingStore::flush() {
  impl_->run([](const Database&) {});
}

void RecordingStore::close() {
  impl_->stop_writer();
  std::lock_guard lock(impl_->mutex);
  if (!impl_->failure.empty()) throw impl_->failure_error();
}

}  // namespace persuade::store
