#include "persuade/core/atomic_output.hpp"

#include <fcntl.h>
#include <openssl/evp.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <cerrno>
#include <cstring>
#include <sstream>

#include "persuade/core/error.hpp"

namespace persuade {
namespace fs = std::filesystem;
namespace {

std::atomic<unsigned> g_temp_counter{0};

void fsync_path(const fs::path& path, int flags) {
  const int fd = ::open(path.c_str(), flags | O_CLOEXEC);
  if (fd < 0) return;  // best effort for directories on odd file systems
  ::fsync(fd);
  ::close(fd);
}

}  // namespace

AtomicOutput::AtomicOutput(fs::path final_path) : final_(std::move(final_path)) {
  const fs::path dir = final_.has_parent_path() ? final_.parent_path() : fs::path(".");
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    throw RunError(SourceLocation{final_.string(), {}, {}}, "output directory does not exist");
  }
  temp_ = final_;
  temp_ += ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(g_temp_counter++);
  out_.open(temp_, std::ios::binary | std::ios::trunc);
  if (!out_) {
    throw RunError(SourceLocation{final_.string(), {}, {}},
                   std::string("cannot write (") + std::strerror(errno) + ")");
  }
}

AtomicOutput::~AtomicOutput() {
  if (!committed_) {
    out_.close();
    std::error_code ec;
    fs::remove(temp_, ec);
  }
}

void AtomicOutput::commit() {
  out_.flush();
  const bool ok = static_cast<bool>(out_);
  out_.close();
  if (!ok) {
    throw RunError(SourceLocation{final_.string(), {}, {}}, "write failed (disk full?)");
  }
  fsync_path(temp_, O_RDONLY);
  std::error_code ec;
  fs::rename(temp_, final_, ec);
  if (ec) {
    throw RunError(SourceLocation{final_.string(), {}, {}}, "cannot rename into place: " + ec.message());
  }
  committed_ = true;
  fsync_path(final_.has_parent_path() ? final_.parent_path() : fs::path("."), O_RDONLY | O_DIRECTORY);
}

void write_file_atomically(const fs::path& path, std::string_view contents) {
  AtomicOutput out(path);
  out.stream().write(contents.data(), static_cast<std::streamsize>(contents.size()));
  out.commit();
}

std::string read_file(const fs::path& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) {
    throw InputError(SourceLocation{path.string(), {}, {}}, "is a directory, expected a file");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw InputError(SourceLocation{path.string(), {}, {}},
                     std::string("cannot open (") + std::strerror(errno) + ")");
  }
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

namespace {
std::string digest_hex(EVP_MD_CTX* ctx) {
  std::array<unsigned char, EVP_MAX_MD_SIZE> digest{};
  unsigned int length = 0;
  EVP_DigestFinal_ex(ctx, digest.data(), &length);
  static constexpr char kHex[] = "0123456789abcdef";
  std::string out;
  for (unsigned i = 0; i < length; ++i) {
    out += kHex[digest[i] >> 4];
    out += kHex[digest[i] & 15];
  }
  return out;
}
}  // namespace

std::string sha256_hex(std::string_view bytes) {
  EVP_MD_CTX* ctx = EVP_MD_CTX_new();
  EVP_DigestInit_ex(ctx, EVP_sha256(), nullptr);
  EVP_DigestUpdate(ctx, bytes.data(), bytes.size());
  std::string out = digest_hex(ctx);
  EVP_MD_CTX_free(ctx);
  return out;
}

std::string sha256_file_hex(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw InputError(SourceLocation{path.string(), {}, {}},
                     std::string("cannot open (") + std::strerror(errno) + ")");
  }
  EVP_MD_CTX* ctx = EVP_MD_CTX_new();
  EVP_DigestInit_ex(ctx, EVP_sha256(), nullptr);
  std::array<char, 1 << 16> buffer{};
  while (in) {
    in.read(buffer.data(), buffer.size());
    EVP_DigestUpdate(ctx, buffer.data(), static_cast<std::size_t>(in.gcount()));
  }
  std::string out = digest_hex(ctx);
  EVP_MD_CTX_free(ctx);
  return out;
}

}  // namespace persuade
