#include "export_common.hpp"

#include "persuade/core/text.hpp"

#include <unistd.h>

#include <charconv>
#include <cmath>
#include <system_error>

#include "persuade/core/error.hpp"
#include "sqlite.hpp"

namespace persuade::store::detail {
namespace fs = std::filesystem;

StagingDirectory::StagingDirectory(fs::path out) : out_(std::move(out)) {
  std::error_code ec;
  if (fs::exists(out_, ec)) {
    if (!fs::is_directory(out_, ec) || !fs::is_empty(out_, ec)) {
      throw_input(out_, "output directory already exists and is not empty");
    }
  }
  const fs::path parent = out_.has_parent_path() ? out_.parent_path() : fs::path(".");
  if (!fs::is_directory(parent, ec)) {
    throw_input(out_, "cannot create output directory (parent folder does not exist)");
  }
  staging_ = out_;
  staging_ += ".tmp-" + std::to_string(::getpid());
  fs::remove_all(staging_, ec);
  if (!fs::create_directory(staging_, ec)) {
    throw_run(out_, "cannot create output directory (" + ec.message() + ")");
  }
}

StagingDirectory::~StagingDirectory() {
  if (!committed_) {
    std::error_code ec;
    fs::remove_all(staging_, ec);
  }
}

fs::path StagingDirectory::file(const fs::path& relative) const {
  const fs::path full = staging_ / relative;
  std::error_code ec;
  fs::create_directories(full.parent_path(), ec);
  if (ec) throw_run(out_ / relative, "cannot create folder (" + ec.message() + ")");
  return full;
}

void StagingDirectory::commit() {
  std::error_code ec;
  // rename(2) replaces an empty directory, which is the only kind allowed.
  fs::rename(staging_, out_, ec);
  if (ec) throw_run(out_, "cannot move the export into place (" + ec.message() + ")");
  committed_ = true;
}

TextSink::TextSink(const fs::path& path, bool gzip, std::string final_name)
    : final_name_(std::move(final_name)) {
  if (gzip) {
    // Level 6 as gzip(1); zlib writes mtime 0, so exports are reproducible.
    gz_ = gzopen(path.c_str(), "wb6");
    ok_ = gz_ != nullptr;
  } else {
    plain_.open(path, std::ios::binary | std::ios::trunc);
    ok_ = static_cast<bool>(plain_);
  }
  if (!ok_) throw_run(final_name_, "cannot write export file");
}

TextSink::~TextSink() {
  if (gz_) gzclose(gz_);
}

void TextSink::write(std::string_view text) {
  buffer_.append(text);
  maybe_flush();
}

void TextSink::flush() {
  if (buffer_.empty()) return;
  if (gz_) {
    ok_ = ok_ && gzwrite(gz_, buffer_.data(), static_cast<unsigned>(buffer_.size())) ==
                     static_cast<int>(buffer_.size());
  } else {
    plain_.write(buffer_.data(), static_cast<std::streamsize>(buffer_.size()));
    ok_ = ok_ && static_cast<bool>(plain_);
  }
  buffer_.clear();
  if (!ok_) throw_run(final_name_, "cannot write export file (disk full?)");
}

void TextSink::close() {
  if (closed_) return;
  flush();
  closed_ = true;
  if (gz_) {
    ok_ = gzclose(gz_) == Z_OK;
    gz_ = nullptr;
  } else {
    plain_.close();
    ok_ = ok_ && !plain_.fail();
  }
  if (!ok_) throw_run(final_name_, "cannot write export file (disk full?)");
}

void append_number(std::string& out, double value, std::string_view missing) {
  if (std::isnan(value)) {
    out.append(missing);
    return;
  }
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  out.append(buffer, result.ptr);
}

void append_number(std::string& out, std::int64_t value) {
  char buffer[24];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  out.append(buffer, result.ptr);
}

void append_csv_field(std::string& out, std::string_view text) {
  out += text::csv_quote(text);
}

void append_tsv_text(std::string& out, std::string_view text) {
  if (text.empty()) {
    out.append("n/a");
    return;
  }
  for (char c : text) out.push_back(c == '\t' || c == '\n' || c == '\r' ? ' ' : c);
}

void write_text_file(const fs::path& path, std::string_view contents,
                     const std::string& final_name) {
  TextSink sink(path, false, final_name);
  sink.write(contents);
  sink.close();
}

}  // namespace persuade::store::detail
