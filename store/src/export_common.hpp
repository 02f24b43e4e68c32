#pragma once
// Pieces shared by the BIDS and CSV exporters: a staging directory renamed
// into place on success, gzip and plain text writers that report failures,
// and number formatting.
#include <zlib.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

namespace persuade::store::detail {

/// "<out>.tmp-<pid>" next to `out`; removed on destruction unless commit()
/// renamed it onto `out`. Throws InputError when `out` exists and is not an
/// empty directory, RunError when the staging directory cannot be made.
class StagingDirectory {
 public:
  explicit StagingDirectory(std::filesystem::path out);
  ~StagingDirectory();
  StagingDirectory(const StagingDirectory&) = delete;
  StagingDirectory& operator=(const StagingDirectory&) = delete;

  const std::filesystem::path& path() const { return staging_; }
  /// Creates `relative`'s parent folders inside the staging directory and
  /// returns the full path.
  std::filesystem::path file(const std::filesystem::path& relative) const;
  void commit();

 private:
  std::filesystem::path out_;
  std::filesystem::path staging_;
  bool committed_ = false;
};

/// Buffered text output to a plain or gzip file; close() throws RunError
/// naming `final_name` (the user-visible path) when anything failed.
class TextSink {
 public:
  TextSink(const std::filesystem::path& path, bool gzip, std::string final_name);
  ~TextSink();
  TextSink(const TextSink&) = delete;
  TextSink& operator=(const TextSink&) = delete;

  void write(std::string_view text);
  std::string& buffer() { return buffer_; }
  /// Flushes the buffer when it is large.
  void maybe_flush() {
    if (buffer_.size() >= (1u << 16)) flush();
  }
  void close();

 private:
  void flush();
  std::string final_name_;
  gzFile gz_ = nullptr;
  std::ofstream plain_;
  std::string buffer_;
  bool ok_ = true;
  bool closed_ = false;
};

/// Shortest text that reads back as the same double; `missing` for NaN.
void append_number(std::string& out, double value, std::string_view missing);
void append_number(std::string& out, std::int64_t value);
/// A CSV field: quoted when it holds a comma, quote or line break.
void append_csv_field(std::string& out, std::string_view text);
/// A TSV cell: tabs and line breaks become spaces; empty -> "n/a".
void append_tsv_text(std::string& out, std::string_view text);

/// Writes a whole small text file (JSON, TSV) into the staging directory.
void write_text_file(const std::filesystem::path& path, std::string_view contents,
                     const std::string& final_name);

}  // namespace persuade::store::detail
