// Output files that appear whole or not at all.
//
// Every file Vantage writes goes first to a temporary file in the destination's folder (so the final rename
// stays on one file system and is atomic) and is renamed into place only once all bytes are written; a failure
// removes the temporary file and leaves no partial output behind.
#pragma once

#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace vantage {

// Throws InputError (file = path) when the folder is missing or not writable, or the write fails.
void write_file_atomically(const std::string& path, std::string_view contents);

// Writes every file to its temporary first and renames them only when all were written, so that a failure on
// any one (say, the third PNG of a render) leaves none of them behind.
void write_files_atomically(const std::vector<std::pair<std::string, std::string>>& path_and_contents);

}  // namespace vantage
