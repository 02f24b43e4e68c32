#pragma once
// Reading large gaze files fast: the memory-mapped file, huge pages for the
// trace, line-aligned chunks and the worker threads that parse them.
#include <sys/mman.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <system_error>
#include <thread>
#include <vector>

#include "persuade/core/gaze.hpp"

namespace persuade::analysis::detail {

// Asks for transparent huge pages on a large buffer about to be filled:
// first-touch page faults otherwise dominate reading 10^7 samples.
template <class T>
void advise_huge_pages(std::vector<T>& v) {
  constexpr std::uintptr_t kHuge = 2u << 20;
  const auto begin = reinterpret_cast<std::uintptr_t>(v.data());
  const std::uintptr_t end = begin + v.capacity() * sizeof(T);
  const std::uintptr_t first = (begin + kHuge - 1) & ~(kHuge - 1);
  if (end > first + kHuge) {
    ::madvise(reinterpret_cast<void*>(first), (end - first) & ~(kHuge - 1), MADV_HUGEPAGE);
  }
}

// Reserves the trace for the number of lines in `body`, estimated from the
// mean length of its first lines (a full count would cost a pass over the
// file); the vectors still grow if the estimate is short.
void reserve_for(GazeTrace& trace, std::string_view body);

// Read-only memory map of a file (falls back to reading for non-regular
// files such as pipes).
class MappedFile {
 public:
  explicit MappedFile(const std::filesystem::path& path);
  ~MappedFile();
  MappedFile(const MappedFile&) = delete;
  MappedFile& operator=(const MappedFile&) = delete;
  std::string_view text() const { return data_ ? std::string_view(data_, size_) : fallback_; }

 private:
  const char* data_ = nullptr;
  std::size_t size_ = 0;
  std::string fallback_;
};

// Splits the sample lines text[pos, end) into line-aligned chunks, one per
// usable CPU and at least 4 MB (kParallelMinBytes) each; returns the chunk
// boundaries (first pos, last text.size()), a single chunk for small inputs.
std::vector<std::size_t> line_aligned_chunks(std::string_view text, std::size_t pos);

// Runs work(k) for k in [0, n) on n - 1 extra threads and this one; returns
// false when a thread could not be started (then nothing ran).
template <class Work>
bool run_on_threads(std::size_t n, Work&& work) {
  std::vector<std::thread> workers;
  workers.reserve(n - 1);
  try {
    for (std::size_t k = 1; k < n; ++k) workers.emplace_back([&work, k] { work(k); });
  } catch (const std::system_error&) {
    for (auto& w : workers) w.join();
    return false;
  }
  work(0);
  for (auto& w : workers) w.join();
  return true;
}

// Lines in text[begin, end): newlines, plus one for a last line without one.
// Eight bytes at a time (a memchr call per 30-byte line costs more than the
// count): a byte of x = word ^ "\n\n..." is zero exactly when its high bit
// stays clear in ((x & 0x7f..) + 0x7f..) | x.
std::size_t count_lines(std::string_view text, std::size_t begin, std::size_t end);

}  // namespace persuade::analysis::detail
