// Reading an input file whole, with the checks every reader needs first: it exists, it is a regular file (a
// device such as /dev/zero, a FIFO or a folder has no end a reader could trust) and it is not larger than what
// the reader can sensibly hold.
#pragma once

#include <cstdint>
#include <string>

namespace vantage {

// Throws InputError(path, 0, "file", path, expected) where `expected` says what `what` must be (e.g. "OctoMap
// file") and why this one is not.
void check_input_file(const std::string& path, const std::string& what, std::uintmax_t max_bytes);
std::string read_input_file(const std::string& path, const std::string& what, std::uintmax_t max_bytes);

// Whether `path` names a regular file (links followed), and whether anything is there at all: false where the
// system cannot tell (a name too long, a folder without permission), never an exception, for the checks that then
// name the field the path came from. (std::filesystem's own overloads throw filesystem_error there: found by
// fuzzing a robot file whose camera path was 300 bytes of 0xff.)
bool is_regular_input_file(const std::string& path);
bool input_path_exists(const std::string& path);

inline constexpr std::uintmax_t kMaxTextInputBytes = std::uintmax_t(1) << 30;  // pose lists, trajectories: 1 GiB
inline constexpr std::uintmax_t kMaxYamlInputBytes = std::uintmax_t(64) << 20;  // scenes, cameras, robots: 64 MiB
inline constexpr std::uintmax_t kMaxMapInputBytes = std::uintmax_t(16) << 30;   // OctoMap files: 16 GiB

}  // namespace vantage
