// Bad store files, schema and protocol mismatches, and write failures: the
// exact message a user reads, and nothing committed is lost.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "persuade/core/atomic_output.hpp"
#include "persuade/core/error.hpp"
#include "persuade/store/fault_injection.hpp"
#include "persuade/store/recording_store.hpp"
#include "persuade/store/store_reader.hpp"
#include "store_fixture.hpp"
#include "test_support.hpp"

namespace persuade::store {
namespace {
namespace fs = std::filesystem;
using persuade::testing::read_text;
using persuade::testing::TempDir;
using persuade::testing::write_text;
using namespace persuade::store::testing;

template <class F>
std::string input_error_of(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  } catch (const std::exception& e) {
    return std::string("wrong exception: ") + e.what();
  }
  return "no exception";
}

template <class F>
std::string run_error_of(F&& f) {
  try {
    f();
  } catch (const RunError& e) {
    return e.what();
  } catch (const std::exception& e) {
    return std::string("wrong exception: ") + e.what();
  }
  return "no exception";
}

void sql(const fs::path& path, const char* statement) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(db, statement, nullptr, nullptr, nullptr), SQLITE_OK)
      << sqlite3_errmsg(db);
  sqlite3_close(db);
}

TEST(StoreOpen, MissingFileNamesTheFile) {
  TempDir dir;
  const auto path = dir / "nope.persuade";
  EXPECT_EQ(input_error_of([&] { StoreReader r(path); }),
            path.string() + ": cannot open recording store (No such file or directory)");
  EXPECT_EQ(input_error_of([&] { RecordingStore::open(path); }),
            path.string() + ": cannot open recording store (No such file or directory)");
}

TEST(StoreOpen, FileThatIsNotSqliteIsRefused) {
  TempDir dir;
  const auto path = dir / "notes.persuade";
  write_text(path, "subject\ttrial\nS01\t1\n");
  EXPECT_EQ(input_error_of([&] { StoreReader r(path); }),
            path.string() + ": not a recording store (file is not an SQLite database)");
}

TEST(StoreOpen, EmptyFileIsRefused) {
  TempDir dir;
  const auto path = dir / "empty.persuade";
  write_text(path, "");
  EXPECT_EQ(input_error_of([&] { StoreReader r(path); }),
            path.string() + ": not a recording store (empty file)");
}

TEST(StoreOpen, TruncatedStoreIsReportedCorrupt) {
  TempDir dir;
  const auto path = dir / "truncated.persuade";
  make_populated_store(path);
  const auto size = fs::file_size(path);
  fs::resize_file(path, size / 2);
  const std::string message = input_error_of([&] { StoreReader r(path); });
  EXPECT_EQ(message.rfind(path.string() + ": corrupt recording store (", 0), 0u) << message;
  EXPECT_EQ(message.find('\n'), std::string::npos) << "one line: " << message;
}

TEST(StoreOpen, DamagedPagesFailTheIntegrityCheck) {
  TempDir dir;
  const auto path = dir / "damaged.persuade";
  make_populated_store(path);
  // Overwrite the middle of the file (sample pages) with a pattern.
  std::string bytes = read_text(path);
  ASSERT_GT(bytes.size(), 16384u);
  for (std::size_t i = bytes.size() / 2; i < bytes.size() / 2 + 3000; ++i) bytes[i] = '\x5a';
  write_text(path, bytes);
  const std::string message = input_error_of([&] { StoreReader r(path, IntegrityCheck::full); });
  EXPECT_EQ(message.rfind(path.string() + ": corrupt recording store (", 0), 0u) << message;
  EXPECT_EQ(message.find('\n'), std::string::npos) << "one line: " << message;
}

TEST(StoreOpen, OtherSchemaVersionIsRefused) {
  TempDir dir;
  const auto path = dir / "future.persuade";
  make_populated_store(path);
  sql(path, "PRAGMA user_version = 7");
  EXPECT_EQ(
      input_error_of([&] { StoreReader r(path); }),
      path.string() + ": store schema version 7 is not supported (this program reads version 3)");
  EXPECT_EQ(
      input_error_of([&] { RecordingStore::open(path); }),
      path.string() + ": store schema version 7 is not supported (this program reads version 3)");
}

int user_version_of(const fs::path& path) {
  sqlite3* db = nullptr;
  EXPECT_EQ(sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr), SQLITE_OK);
  sqlite3_stmt* st = nullptr;
  sqlite3_prepare_v2(db, "PRAGMA user_version", -1, &st, nullptr);
  const int version = sqlite3_step(st) == SQLITE_ROW ? sqlite3_column_int(st, 0) : -1;
  sqlite3_finalize(st);
  sqlite3_close(db);
  return version;
}

// Schema version 1 (before the validation points' BCEA and the samples'
// confidence): read as is, the BCEA reads as NaN; opened for writing, the
// store is migrated to the current version and every earlier value is kept.
TEST(StoreOpen, VersionOneStoresAreReadAndMigratedOnWrite) {
  TempDir dir;
  const auto path = dir / "v1.persuade";
  const auto session = make_populated_store(path).session_s01;
  const auto before = StoreReader(path).validations(session);
  ASSERT_FALSE(before.empty());
  ASSERT_FALSE(before.front().points.empty());
  sql(path,
      "ALTER TABLE validation_point DROP COLUMN precision_bcea_px2; "
      "ALTER TABLE validation_point DROP COLUMN precision_bcea_deg2; "
      "ALTER TABLE sample DROP COLUMN confidence; ALTER TABLE calibration DROP COLUMN map_json; "
      "PRAGMA user_version = 1");
  {
    const auto old = StoreReader(path).validations(session);
    ASSERT_EQ(old.size(), before.size());
    EXPECT_EQ(old.front().points.front().accuracy_deg, before.front().points.front().accuracy_deg);
    EXPECT_TRUE(std::isnan(old.front().points.front().precision_bcea_deg2));
  }
  RecordingStore::open(path).reset();
  StoreReader migrated(path);
  const auto after = migrated.validations(session);
  EXPECT_EQ(after.front().points.front().accuracy_deg, before.front().points.front().accuracy_deg);
  EXPECT_TRUE(std::isnan(after.front().points.front().precision_bcea_deg2));
  EXPECT_EQ(user_version_of(path), 3);
}

// Schema version 2 (before the samples' confidence and the calibration
// map's JSON): the samples read back with NaN confidence and the calibration
// without a map, the same before and after the migration on write.
TEST(StoreOpen, VersionTwoStoresReadSamplesWithoutConfidenceAndMigrate) {
  TempDir dir;
  const auto path = dir / "v2.persuade";
  const auto session = make_populated_store(path).session_s01;
  const auto before = StoreReader(path).raw_samples(session);
  ASSERT_FALSE(before.empty());
  ASSERT_FALSE(std::isnan(before.front().confidence)) << "the fixture records a confidence";
  ASSERT_FALSE(StoreReader(path).calibrations(session).front().map_json.empty());
  sql(path,
      "ALTER TABLE sample DROP COLUMN confidence; ALTER TABLE calibration DROP COLUMN map_json; "
      "PRAGMA user_version = 2");
  const auto check = [&](const std::vector<GazeSample>& got) {
    ASSERT_EQ(got.size(), before.size());
    for (std::size_t i = 0; i < got.size(); ++i) {
      EXPECT_EQ(got[i].device_time_us, before[i].device_time_us);
      EXPECT_EQ(got[i].flags, before[i].flags);
      EXPECT_TRUE(std::isnan(got[i].confidence));
    }
  };
  check(StoreReader(path).raw_samples(session));
  EXPECT_TRUE(StoreReader(path).calibrations(session).front().map_json.empty());
  RecordingStore::open(path).reset();
  EXPECT_EQ(user_version_of(path), 3);
  check(StoreReader(path).raw_samples(session));
  EXPECT_TRUE(StoreReader(path).calibrations(session).front().map_json.empty());
}

TEST(StoreOpen, SqliteFileOfAnotherProgramIsRefused) {
  TempDir dir;
  const auto path = dir / "other.db";
  sql(path, "CREATE TABLE t(x)");
  EXPECT_EQ(input_error_of([&] { StoreReader r(path); }),
            path.string() + ": not a persuade recording store (schema version 0)");
}

TEST(StoreOpen, CreateRefusesAnExistingFile) {
  TempDir dir;
  const auto path = dir / "study.persuade";
  make_populated_store(path);
  EXPECT_EQ(input_error_of([&] { RecordingStore::create(path, make_study()); }),
            path.string() + ": recording store already exists");
}

TEST(StoreOpen, OtherProtocolVersionIsRefusedAndTheStoreUntouched) {
  TempDir dir;
  const auto path = dir / "study.persuade";
  make_populated_store(path);
  const std::string before = sha256_file_hex(path);
  StudyInfo other = make_study();
  other.protocol_version = "2.0";
  other.protocol_hash = "99aa" + other.protocol_hash.substr(4);
  EXPECT_EQ(input_error_of([&] { RecordingStore::open_or_create(path, other); }),
            path.string() +
                ": store was recorded with protocol version 1.0 (hash 3f2a9c0d5e6b), the protocol "
                "is version 2.0 (hash 99aa9c0d5e6b)");
  EXPECT_EQ(sha256_file_hex(path), before);
  // A read-only WAL reader may leave an empty -wal beside the file, never data.
  const fs::path wal = path.string() + "-wal";
  if (fs::exists(wal)) {
    EXPECT_EQ(fs::file_size(wal), 0u);
  }
}

TEST(StoreOpen, SameProtocolReopensAndAppends) {
  TempDir dir;
  const auto path = dir / "study.persuade";
  make_populated_store(path);
  {
    auto store = RecordingStore::open_or_create(path, make_study());
    store->add_subject(make_subject("S03", 2));
    store->close();
  }
  EXPECT_EQ(StoreReader(path).subjects().size(), 3u);
}

TEST(StoreRequests, DuplicateSubjectIsBadInputAndTheStoreCarriesOn) {
  TempDir dir;
  const auto path = dir / "study.persuade";
  auto store = RecordingStore::create(path, make_study());
  store->add_subject(make_subject("S01", 0));
  EXPECT_EQ(input_error_of([&] { store->add_subject(make_subject("S01", 1)); }),
            path.string() + ": subject 'S01' already exists");
  EXPECT_EQ(
      input_error_of([&] { store->add_subject(make_subject("Jane Doe", 1)); }),
      path.string() +
          ": subject code 'Jane Doe' must be 1 to 64 letters, digits, '-' or '_' (a pseudonym)");
  EXPECT_EQ(input_error_of([&] { store->set_subject_status("S09", SubjectStatus::excluded, "x"); }),
            path.string() + ": subject 'S09' does not exist");
  EXPECT_EQ(input_error_of([&] { store->finish_trial(42, 0, TrialStatus::complete, 0); }),
            path.string() + ": trial 42 does not exist");
  store->add_subject(make_subject("S02", 1));
  store->close();
  EXPECT_EQ(StoreReader(path).subjects().size(), 2u);
}

class StoreWriteFailure : public ::testing::Test {
 protected:
  void SetUp() override {
    fault::register_faulty_vfs();
    fault::set_write_limit(-1);
  }
  void TearDown() override { fault::set_write_limit(-1); }
};

TEST_F(StoreWriteFailure, FullDiskIsARunErrorAndCommittedDataStays) {
  TempDir dir;
  const auto path = dir / "full.persuade";
  const std::string expected = path.string() +
                               ": cannot write recording store (database or disk is full); "
                               "everything committed before the failure is kept";
  {
    auto store =
        RecordingStore::create(path, make_study(), StoreOptions{.vfs = fault::kFaultyVfsName});
    store->add_subject(make_subject("S01", 0));
    SessionRecord s;
    s.subject_code = "S01";
    const auto session = store->begin_session(s);
    for (std::int64_t i = 0; i < 300; ++i) store->record_sample(session, make_sample(i));
    store->flush();
    fault::set_write_limit(0);  // the disk is now full
    for (std::int64_t i = 300; i < 400; ++i) store->record_sample(session, make_sample(i));
    EXPECT_EQ(run_error_of([&] { store->flush(); }), expected);
    EXPECT_TRUE(store->failed());
    EXPECT_GT(fault::failed_writes(), 0);
    EXPECT_EQ(run_error_of([&] { store->add_subject(make_subject("S02", 1)); }), expected);
    store->record_sample(session, make_sample(400));  // refused quietly, counted
    EXPECT_EQ(store->stats().dropped, 101);
    EXPECT_EQ(store->stats().samples_committed, 300);
    EXPECT_EQ(run_error_of([&] { store->close(); }), expected);
  }
  fault::set_write_limit(-1);
  const StoreReader reader(path, IntegrityCheck::full);
  EXPECT_EQ(reader.integrity_check(), "ok");
  EXPECT_EQ(reader.sample_count(1), 300);
  EXPECT_EQ(reader.raw_samples(1).back().index, 299);
  EXPECT_EQ(reader.subjects().size(), 1u);
}

TEST_F(StoreWriteFailure, EnvironmentVariableInjectsTheFailureWithoutCodeChanges) {
  TempDir dir;
  const auto path = dir / "env.persuade";
  {
    auto store = RecordingStore::create(path, make_study());
    store->add_subject(make_subject("S01", 0));
    SessionRecord s;
    s.subject_code = "S01";
    store->begin_session(s);
    store->close();
  }
  ::setenv(fault::kWriteLimitEnv, "20000", 1);
  auto store = RecordingStore::open(path);
  ::unsetenv(fault::kWriteLimitEnv);
  std::int64_t i = 0;
  bool failed = false;
  for (; i < 100000 && !failed; i += 100) {
    for (std::int64_t k = i; k < i + 100; ++k) store->record_sample(1, make_sample(k));
    try {
      store->flush();
    } catch (const RunError&) {
      failed = true;
    }
  }
  EXPECT_TRUE(failed) << "writes never failed";
  const std::int64_t committed = store->stats().samples_committed;
  EXPECT_THROW(store->close(), RunError);
  fault::set_write_limit(-1);
  const StoreReader reader(path, IntegrityCheck::full);
  EXPECT_EQ(reader.sample_count(1), committed);
}

}  // namespace
}  // namespace persuade::store
