#pragma once
// The writing side of the recording store: one SQLite file per study, WAL
// journal while open (switched back to a rollback journal on a clean close,
// so readers of a closed store create no side files), synchronous=FULL,
// written by one writer thread.
//
// Guarantees (tested in tests/store/):
//  - Samples and messages handed to record_*() are committed by the writer
//    thread in transactions at least every `commit_interval_ms` (default
//    50 ms), so a crash (SIGKILL, power loss) loses at most the last 100 ms.
//  - record_*() never touches the disk: it appends to an in-memory queue
//    under a short mutex and returns. It is safe to call from the tracker's
//    consumer thread and the presenter at the same time.
//  - The metadata calls (add_subject, begin_trial, ...) run on the writer
//    thread too, after everything queued before them, and return once their
//    transaction is committed. They do disk I/O: do not call them from the
//    acquisition thread or inside a frame.
//  - A write failure (disk full, I/O error) rolls back only the transaction
//    in progress; everything committed before stays. The store then refuses
//    further work: every later call except record_*() throws RunError naming
//    the file and the SQLite error; record_*() drops silently (see stats()).
//
// Thread safety: all member functions may be called from any thread.
#include <atomic>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <string>

#include "persuade/store/records.hpp"

namespace persuade::store {

/// How commits reach the disk. full (default): every commit fsyncs the WAL,
/// so the 100 ms bound also holds across power loss / OS crash. normal: the
/// WAL is synced only at checkpoints; a killed process still loses nothing
/// committed, but power loss may undo the last commits (never corrupts).
enum class Durability { full, normal };

struct StoreOptions {
  /// Longest time a queued sample waits before its transaction commits.
  int commit_interval_ms = 50;
  /// Samples + messages held in memory at most; beyond, record_*() drops and
  /// counts (stats().dropped). 2^22 ~ 19 h at 60 Hz, 35 min at 2 kHz.
  std::size_t queue_capacity = std::size_t{1} << 22;
  /// SQLite VFS name; empty: the default. The fault-injection VFS
  /// (fault_injection.hpp) is used when PERSUADE_STORE_FAULT_WRITE_LIMIT is
  /// set in the environment and this is empty.
  std::string vfs;
  Durability durability = Durability::full;
};

struct WriterStats {
  std::int64_t samples_committed = 0;
  std::int64_t messages_committed = 0;
  std::int64_t transactions = 0;
  std::int64_t dropped = 0;    ///< record_*() calls refused (queue full or failed)
  std::int64_t max_batch = 0;  ///< largest number of rows in one transaction
  double max_commit_ms = 0;    ///< longest transaction (insert + commit + fsync)
};

class RecordingStore {
 public:
  /// Creates a new store at `path` for `study`. Throws InputError when the
  /// file already exists, RunError when it cannot be created.
  static std::unique_ptr<RecordingStore> create(const std::filesystem::path& path, StudyInfo study,
                                                StoreOptions options = {});
  /// Opens an existing store for writing. Throws InputError when the file is
  /// missing, not a store, corrupt, or of another schema version.
  static std::unique_ptr<RecordingStore> open(const std::filesystem::path& path,
                                              StoreOptions options = {});
  /// Opens the store when it exists and was created for the same protocol
  /// (hash and version), creates it otherwise. A store of another protocol
  /// version -> InputError "<path>: store was recorded with protocol version
  /// A (hash H1...), the protocol is version B (hash H2...)"; the file is not
  /// touched.
  static std::unique_ptr<RecordingStore> open_or_create(const std::filesystem::path& path,
                                                        StudyInfo study, StoreOptions options = {});

  RecordingStore(const RecordingStore&) = delete;
  RecordingStore& operator=(const RecordingStore&) = delete;
  /// Flushes and closes; errors are swallowed (call close() to see them).
  ~RecordingStore();

  const std::filesystem::path& path() const;
  /// The study as stored (read at open).
  const StudyInfo& study() const;

  // --- metadata: synchronous, committed on return ----------------------
  /// Throws InputError "<path>: subject 'X' already exists" on a duplicate.
  void add_subject(const SubjectRecord& subject);
  /// Throws InputError when the subject does not exist.
  void set_subject_status(const std::string& code, SubjectStatus status, const std::string& reason);
  /// Returns the new session id. number == 0 takes the next free number.
  std::int64_t begin_session(SessionRecord session);
  /// Records the session's end (wall clock now).
  void end_session(std::int64_t session_id);
  std::int64_t add_calibration(const CalibrationRecord& calibration);
  std::int64_t add_validation(const ValidationRecord& validation);
  /// Inserts a trial attempt with status incomplete (unless told otherwise)
  /// and returns its id. attempt == 0 takes the next free attempt number for
  /// (subject, position).
  std::int64_t begin_trial(TrialRecord trial);
  /// Stimulus offset, final status and dropped frames of a running attempt.
  /// `onset_device_us`, when given, replaces the onset recorded by
  /// begin_trial (which runs before the stimulus appears).
  void finish_trial(std::int64_t trial_id, TimeUs offset_device_us, TrialStatus status,
                    std::int64_t dropped_frames,
                    std::optional<TimeUs> onset_device_us = std::nullopt);
  void set_trial_status(std::int64_t trial_id, TrialStatus status);

  // --- streaming: never blocks on disk ---------------------------------
  /// Queues one sample of `session_id`. (session_id, sample.index) is unique.
  void record_sample(std::int64_t session_id, const GazeSample& sample);
  void record_samples(std::int64_t session_id, std::span<const GazeSample> samples);
  void record_message(std::int64_t session_id, const Message& message,
                      std::optional<std::int64_t> trial_id = std::nullopt);

  /// Blocks until everything queued so far is committed. Throws RunError
  /// when the store has failed.
  void flush();
  /// Flushes, stops the writer thread and closes the file. Idempotent.
  /// Throws RunError when a write failed at any point.
  void close();
  /// True once a write has failed (cheap; callable from any thread).
  bool failed() const;
  WriterStats stats() const;

  struct Impl;

 private:
  explicit RecordingStore(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace persuade::store
