#pragma once
// A test seam for "disk full": an SQLite VFS that forwards to the default
// VFS but fails every write (SQLITE_FULL) once a byte budget is used up.
//
// In-process: register(), then StoreOptions{.vfs = kFaultyVfsName} and
// set_write_limit(bytes). From outside (CLI tests, the fault benchmark):
// set PERSUADE_STORE_FAULT_WRITE_LIMIT=<bytes> in the environment of a
// process that opens a RecordingStore; its writes fail past that many bytes
// (counted from the store's open in that process).
//
// The budget is process-wide (all files opened through the VFS). Thread-safe.
#include <cstdint>

namespace persuade::store::fault {

inline constexpr const char* kFaultyVfsName = "persuade-faulty";
inline constexpr const char* kWriteLimitEnv = "PERSUADE_STORE_FAULT_WRITE_LIMIT";

/// Registers the VFS with SQLite (idempotent; not made the default).
void register_faulty_vfs();
/// Writes fail once `bytes` more bytes have been written; negative: never.
void set_write_limit(std::int64_t bytes);
/// Bytes written through the VFS since the last set_write_limit().
std::int64_t bytes_written();
/// Number of writes refused so far.
std::int64_t failed_writes();

}  // namespace persuade::store::fault
