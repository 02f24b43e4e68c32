#pragma once
// Writing outputs so that a failure leaves no partial file behind: write to a
// temporary sibling, then rename over the final name on commit().
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

namespace persuade {

class AtomicOutput {
 public:
  /// Opens "<final>.tmp-<pid>-<n>" for binary writing. Throws RunError when
  /// the directory does not exist or is not writable.
  explicit AtomicOutput(std::filesystem::path final_path);
  AtomicOutput(const AtomicOutput&) = delete;
  AtomicOutput& operator=(const AtomicOutput&) = delete;
  /// Removes the temporary file unless commit() succeeded.
  ~AtomicOutput();

  std::ofstream& stream() { return out_; }
  const std::filesystem::path& temp_path() const { return temp_; }
  const std::filesystem::path& final_path() const { return final_; }
  /// Flushes, fsyncs and renames onto the final path. Throws RunError.
  void commit();

 private:
  std::filesystem::path final_;
  std::filesystem::path temp_;
  std::ofstream out_;
  bool committed_ = false;
};

/// Writes `contents` to `path` atomically.
void write_file_atomically(const std::filesystem::path& path, std::string_view contents);

/// Reads a whole file. Throws InputError "<path>: cannot open (<reason>)".
std::string read_file(const std::filesystem::path& path);

/// Hex SHA-256 of a byte string / a file's contents (for provenance).
std::string sha256_hex(std::string_view bytes);
std::string sha256_file_hex(const std::filesystem::path& path);

}  // namespace persuade
