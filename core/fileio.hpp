#pragma once
// Safe file writing: every output is written to a temporary name in the same folder and
// renamed over the final name, so an interrupted run never leaves a half-written file under
// a final name. Run folders: apps/run_folder.hpp.
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

namespace softsand {

// Writes `content` to `path` atomically (temporary file + rename). Throws IoError.
void write_file_atomic(const std::filesystem::path& path, std::string_view content);

// Temporary name used while `path` is being written (same folder, so rename is atomic).
std::filesystem::path temporary_name(const std::filesystem::path& path);

// Renames a finished temporary file onto its final name. Throws IoError.
void commit_file(const std::filesystem::path& temporary, const std::filesystem::path& final_path);

// Why `path` cannot be read as an input file: missing, unreadable, a directory or another
// non-regular file (a device such as /dev/zero would never end), or larger than max_bytes.
// Empty when it can be read.
std::string input_file_problem(const std::filesystem::path& path, std::uintmax_t max_bytes);

}  // namespace softsand
