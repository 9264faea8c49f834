#pragma once
// Shared by the tests that run the softsand executable: shell quoting, running a command with
// its output captured, per-process scratch folders, reading a file whole.
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <unistd.h>

namespace softsand::test {

// 'text' for the shell (built with append: g++ 12 warns falsely on "literal" + string).
inline std::string quote(const std::string& text) {
  std::string q(1, '\'');
  q.append(text);
  q.push_back('\'');
  return q;
}

struct Result {
  int code;            // exit code, -1 if the command did not exit normally
  std::string output;  // stdout and stderr
};

// Runs a shell command line with stdout and stderr captured.
inline Result shell(const std::string& cmd) {
  const std::string full = cmd + " 2>&1";
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen(full.c_str(), "r"), pclose);
  std::string out;
  std::array<char, 4096> buf{};
  while (std::fgets(buf.data(), buf.size(), pipe.get())) out += buf.data();
  const int status = pclose(pipe.release());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

// `exe args`, with `env` (e.g. "SOFTSAND_TEST_INTERRUPT_AT=compact:200") put before it.
inline Result run_program(const std::string& exe, const std::string& args, const std::string& env = "") {
  return shell(env + (env.empty() ? "" : " ") + quote(exe) + " " + args);
}

// A fresh, empty folder <tmp>/<prefix><name>_<pid>: the process id because other checkouts on
// the same machine may run the same tests at the same time.
inline std::filesystem::path scratch(const std::string& prefix, const std::string& name) {
  std::string leaf = prefix;
  leaf.append(name).append("_").append(std::to_string(::getpid()));
  const std::filesystem::path d = std::filesystem::temp_directory_path() / leaf;
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

inline bool has(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

}  // namespace softsand::test
