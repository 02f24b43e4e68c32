#pragma once
// Shared by both port implementations: reads and writes on a configured file
// descriptor with poll(2), so hang-ups look the same on a pty and a USB adapter.
#include <cstdint>
#include <span>
#include <string>

#include "persuade/tracker/port.hpp"

namespace persuade::tracker::detail {

ReadResult poll_read(int fd, std::span<std::uint8_t> buffer, int timeout_ms,
                     const std::string& path);
bool poll_write_all(int fd, std::span<const std::uint8_t> bytes, const std::string& path);
/// Throws the user-facing error for a failed open(2)/sp_open with this errno.
[[noreturn]] void throw_open_error(const std::string& path, int error_number);

}  // namespace persuade::tracker::detail
