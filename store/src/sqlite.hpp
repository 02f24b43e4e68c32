#pragma once
// Thin RAII layer over the SQLite C API, private to the store. Every call is
// checked; failures become RunError (or InputError where the caller says the
// file is the user's input) naming the store file.
#include <sqlite3.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

#include "persuade/store/records.hpp"

namespace persuade::store::detail {

/// Thrown inside the writer when SQLite reports an error; carries the code
/// so the writer can tell constraint violations (bad input) from I/O.
struct SqliteFailure {
  int code = SQLITE_ERROR;
  std::string message;
};

class Database {
 public:
  Database() = default;
  Database(const std::filesystem::path& path, int flags, const char* vfs);
  ~Database();
  Database(Database&& other) noexcept;
  Database& operator=(Database&& other) noexcept;
  Database(const Database&) = delete;
  Database& operator=(const Database&) = delete;

  sqlite3* handle() const { return db_; }
  const std::filesystem::path& path() const { return path_; }
  /// Runs SQL without results; throws SqliteFailure.
  void exec(const char* sql) const;
  /// The first column of the first row as integer / text (single-row pragmas).
  std::int64_t query_int(const char* sql) const;
  std::string query_text(const char* sql) const;
  std::int64_t last_insert_id() const { return sqlite3_last_insert_rowid(db_); }
  int changes() const { return sqlite3_changes(db_); }
  std::string error_message() const { return db_ ? sqlite3_errmsg(db_) : "out of memory"; }

 private:
  sqlite3* db_ = nullptr;
  std::filesystem::path path_;
};

class Statement {
 public:
  Statement(const Database& db, const char* sql);
  ~Statement();
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  Statement& bind(int i, std::int64_t v);
  Statement& bind(int i, int v) { return bind(i, static_cast<std::int64_t>(v)); }
  Statement& bind(int i, bool v) { return bind(i, static_cast<std::int64_t>(v ? 1 : 0)); }
  /// NaN binds as NULL (SQLite has no NaN).
  Statement& bind(int i, double v);
  Statement& bind(int i, std::string_view v);
  Statement& bind(int i, const std::string& v) { return bind(i, std::string_view(v)); }
  Statement& bind(int i, const char* v) { return bind(i, std::string_view(v)); }
  Statement& bind(int i, std::optional<std::int64_t> v);
  Statement& bind_null(int i);
  /// Binds `values` to parameters 1, 2, ... in order, so a row's fields are
  /// listed once, in the order of the statement's column list.
  template <class... Values>
  Statement& bind_all(const Values&... values) {
    int i = 0;
    (bind(++i, values), ...);
    return *this;
  }

  /// Steps once: true when a row is available, false when done.
  bool step();
  /// Steps a statement without results to completion.
  void run();
  void reset();

  std::int64_t column_int(int i) const { return sqlite3_column_int64(stmt_, i); }
  /// NULL reads as NaN.
  double column_double(int i) const;
  std::string column_text(int i) const;
  bool column_is_null(int i) const { return sqlite3_column_type(stmt_, i) == SQLITE_NULL; }
  std::optional<std::int64_t> column_optional_int(int i) const;

 private:
  const Database* db_;
  sqlite3_stmt* stmt_ = nullptr;
};

/// The schema of kSchemaVersion, as one script (run inside a transaction).
extern const char* const kSchemaSql;

/// Opens `path` as an existing store and checks it: regular file, SQLite
/// header, readable, `check` integrity, schema version, study row. Throws
/// InputError with the messages documented in store_reader.hpp.
enum class Integrity { none, quick, full };
Database open_existing_store(const std::filesystem::path& path, bool read_only, Integrity check,
                             const char* vfs);

/// Reads the single study row.
StudyInfo read_study(const Database& db);

/// Encoders of list/map columns (JSON text).
std::string encode_doubles(const std::vector<double>& values);
std::vector<double> decode_doubles(const std::string& text);
std::string encode_seeds(const std::map<std::string, std::uint64_t>& seeds);
std::map<std::string, std::uint64_t> decode_seeds(const std::string& text);
std::string encode_fields(const std::map<std::string, std::string>& fields);
std::map<std::string, std::string> decode_fields(const std::string& text);

/// "<path>: <message>" as an InputError / RunError.
[[noreturn]] void throw_input(const std::filesystem::path& path, const std::string& message);
[[noreturn]] void throw_run(const std::filesystem::path& path, const std::string& message);

}  // namespace persuade::store::detail
