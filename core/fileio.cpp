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

}  // namespace softsand
