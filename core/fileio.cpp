#include "core/fileio.hpp"

#include "core/error.hpp"

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <unistd.h>

namespace softsand {

namespace fs = std::filesystem;

fs::path temporary_name(const fs::path& path) {
  static std::atomic<unsigned> counter{0};
  // Built with append: g++ 12 warns falsely (-Wrestrict) on "literal" + std::string chains.
  std::string name(".");
  name.append(path.filename().string()).append(".tmp").append(std::to_string(::getpid()));
  name.append("_").append(std::to_string(counter++));
  return path.parent_path() / name;
}

void commit_file(const fs::path& temporary, const fs::path& final_path) {
  std::error_code ec;
  fs::rename(temporary, final_path, ec);
  if (ec) {
    fs::remove(temporary, ec);
    throw IoError("cannot rename " + temporary.string() + " to " + final_path.string() + ": " + ec.message());
  }
}

void write_file_atomic(const fs::path& path, std::string_view content) {
  const fs::path tmp = temporary_name(path);
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) throw IoError("cannot write " + path.string() + ": " + std::strerror(errno));
  const bool ok = std::fwrite(content.data(), 1, content.size(), f) == content.size();
  const bool closed = std::fclose(f) == 0;
  if (!ok || !closed) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw IoError("cannot write " + path.string() + ": " + std::strerror(errno) + " (disk full?)");
  }
  commit_file(tmp, path);
}

std::string input_file_problem(const fs::path& path, std::uintmax_t max_bytes) {
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (ec || !fs::exists(st)) return "no such file";
  if (fs::is_directory(st)) return "is a directory, not a file";
  if (!fs::is_regular_file(st)) return "is not a regular file (a device, pipe or socket)";
  const std::uintmax_t size = fs::file_size(path, ec);
  if (ec) return "cannot read its size: " + ec.message();
  if (size > max_bytes)
    return "is " + std::to_string(size) + " bytes, above the limit of " + std::to_string(max_bytes) + " bytes";
  if (::access(path.c_str(), R_OK) != 0) return std::string("cannot be read: ") + std::strerror(errno);
  return {};
}

}  // namespace softsand
