// Memory mapping, trace reservation, chunking and line counting for large gaze files.
#include "gaze_large_file.hpp"

#include <fcntl.h>
#include <sched.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cerrno>
#include <cstring>

#include "persuade/core/atomic_output.hpp"
#include "persuade/core/error.hpp"

namespace persuade::analysis::detail {
namespace {

// CPUs this process may run on (its affinity mask: `taskset -c 0` makes the
// parse serial), at least 1.
std::size_t usable_cpus() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (::sched_getaffinity(0, sizeof set, &set) != 0) return 1;
  return static_cast<std::size_t>(std::max(1, CPU_COUNT(&set)));
}

// Below this many bytes of samples a second thread costs more than it saves.
constexpr std::size_t kParallelMinBytes = std::size_t{4} << 20;

}  // namespace

void reserve_for(GazeTrace& trace, std::string_view body) {
  std::size_t pos = 0, lines = 0;
  while (pos < body.size() && lines < 256) {
    const auto nl = body.find('\n', pos);
    pos = nl == std::string_view::npos ? body.size() : nl + 1;
    ++lines;
  }
  if (lines == 0) return;
  const double mean_length = static_cast<double>(pos) / static_cast<double>(lines);
  const auto expected =
      static_cast<std::size_t>(static_cast<double>(body.size()) / mean_length * 1.1) + 64;
  trace.reserve(expected);
  advise_huge_pages(trace.time_us);
  advise_huge_pages(trace.x_px);
  advise_huge_pages(trace.y_px);
  advise_huge_pages(trace.pupil);
  advise_huge_pages(trace.valid);
}

MappedFile::MappedFile(const std::filesystem::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    throw InputError(SourceLocation{path.string(), {}, {}},
                     std::string("cannot open (") + std::strerror(errno) + ")");
  }
  struct stat st {};
  if (::fstat(fd, &st) == 0 && S_ISREG(st.st_mode)) {
    size_ = static_cast<std::size_t>(st.st_size);
    if (size_ > 0) {
      void* p = ::mmap(nullptr, size_, PROT_READ, MAP_PRIVATE | MAP_POPULATE, fd, 0);
      if (p != MAP_FAILED) {
        data_ = static_cast<const char*>(p);
        ::madvise(p, size_, MADV_SEQUENTIAL);
      }
    }
  }
  ::close(fd);
  if (!data_ && size_ == 0) {
    fallback_ = read_file(path);
  } else if (!data_) {
    fallback_ = read_file(path);
    size_ = 0;
  }
}

MappedFile::~MappedFile() {
  if (data_) ::munmap(const_cast<char*>(data_), size_);
}

std::vector<std::size_t> line_aligned_chunks(std::string_view text, std::size_t pos) {
  const std::size_t bytes = text.size() - pos;
  const std::size_t wanted = std::min<std::size_t>({usable_cpus(), 8, bytes / kParallelMinBytes});
  std::vector<std::size_t> bounds{pos};
  for (std::size_t k = 1; k < wanted; ++k) {
    const std::size_t nl = text.find('\n', std::max(bounds.back(), pos + bytes * k / wanted));
    if (nl == std::string_view::npos || nl + 1 >= text.size()) break;
    if (nl + 1 > bounds.back()) bounds.push_back(nl + 1);
  }
  bounds.push_back(text.size());
  return bounds;
}

std::size_t count_lines(std::string_view text, std::size_t begin, std::size_t end) {
  constexpr std::uint64_t kNewlines = 0x0a0a0a0a0a0a0a0aull;
  constexpr std::uint64_t kLow7 = 0x7f7f7f7f7f7f7f7full;
  const char* p = text.data() + begin;
  const char* const stop = text.data() + end;
  std::size_t lines = 0;
  for (; stop - p >= 8; p += 8) {
    std::uint64_t word;
    std::memcpy(&word, p, 8);
    const std::uint64_t x = word ^ kNewlines;
    const std::uint64_t not_zero = ((x & kLow7) + kLow7) | x;
    lines += static_cast<std::size_t>(std::popcount(~not_zero & ~kLow7));
  }
  for (; p < stop; ++p) lines += *p == '\n' ? 1 : 0;
  if (end > begin && text[end - 1] != '\n') ++lines;
  return lines;
}

}  // namespace persuade::analysis::detail
