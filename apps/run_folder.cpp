#include "apps/run_folder.hpp"

#include "apps/version.hpp"
#include "core/error.hpp"
#include "core/fileio.hpp"

#include <regex>

namespace softsand::app {

namespace fs = std::filesystem;

namespace {

// The names softsand writes into a run folder (runner, stage loops, VTK series, sweep).
// tests/apps/test_run_folder.cpp checks that every file of real runs matches.
const std::regex& output_names() {
  static const std::regex re(
      "softsand_run\\.txt|case\\.resolved\\.yaml|log\\.txt|summary\\.json|"
      "stress_strain\\.(csv|png)|(particles|walls|fluid_slice)\\.pvd|particles_peak\\.vtp|"
      "(particles|walls)_[0-9]+\\.vtp|fluid_slice_[0-9]+\\.vti|"
      "(stage|fluid)_[^/]+\\.csv|fracture_[^/]+\\.(png|vti)|checkpoint_[^/]+\\.h5|"
      // sweep folders
      "sweep\\.(csv|json)|ucs_vs_ch(_phic)?\\.png|stress_strain(_norm)?_F[0-9]+\\.png|"
      "[a-z_]+_vs_(p_over_sigma|ucs)\\.png");
  return re;
}

// A marked sub-folder softsand made inside a sweep folder.
bool is_run_subfolder(const std::string& name) {
  static const std::regex re("prep_F[0-9]+|run_F[0-9]+_Ch[0-9]+|prep_Ch[0-9]+(_try[0-9]+)?|inject_Ch[0-9]+_p[0-9]+");
  return std::regex_match(name, re);
}

bool has_marker(const fs::path& dir) {
  std::error_code ec;
  return fs::is_regular_file(fs::symlink_status(dir / kRunFolderMarker, ec));
}

// Removes what softsand wrote in a marked folder; returns what it kept (relative names).
std::vector<std::string> clear_run_outputs(const fs::path& dir, const std::string& prefix) {
  std::vector<std::string> kept;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    const fs::file_status st = e.symlink_status();
    if (fs::is_directory(st) && is_run_subfolder(name) && has_marker(e.path())) {
      auto inner = clear_run_outputs(e.path(), prefix + name + "/");
      kept.insert(kept.end(), inner.begin(), inner.end());
      if (fs::is_empty(e.path(), ec)) fs::remove(e.path(), ec);
    } else if (!fs::is_directory(st) && name != kRunFolderMarker && is_run_output(name)) {
      if (!fs::remove(e.path(), ec) && ec)
        throw IoError("--overwrite: cannot remove " + e.path().string() + ": " + ec.message());
    } else if (name != kRunFolderMarker) {
      kept.push_back(prefix + name);
    }
  }
  if (kept.empty()) fs::remove(dir / kRunFolderMarker, ec);
  return kept;
}

bool inside(const fs::path& file, const fs::path& dir) {
  std::error_code ec;
  const fs::path f = fs::weakly_canonical(fs::absolute(file, ec), ec);
  const fs::path d = fs::weakly_canonical(fs::absolute(dir, ec), ec);
  const fs::path rel = f.lexically_relative(d);
  return !rel.empty() && rel != "." && *rel.begin() != "..";
}

}  // namespace

bool is_run_output(const std::string& filename) {
  // A temporary name of fileio's temporary_name(): ".<final name>.tmp<pid>_<n>".
  static const std::regex tmp("\\.(.+)\\.tmp[0-9]+_[0-9]+");
  std::smatch m;
  if (std::regex_match(filename, m, tmp)) return std::regex_match(m[1].str(), output_names());
  return std::regex_match(filename, output_names());
}

std::vector<std::string> prepare_run_folder(const fs::path& dir, bool overwrite, const std::vector<fs::path>& inputs) {
  std::error_code ec;
  std::vector<std::string> kept;
  if (fs::exists(dir, ec)) {
    if (!fs::is_directory(dir, ec)) throw InputError("output path " + dir.string() + " exists and is not a folder");
    if (!fs::is_empty(dir, ec)) {
      const bool marked = has_marker(dir);
      if (!overwrite)
        throw InputError("output folder " + dir.string() +
                         (marked ? " already holds an earlier run" : " is not empty (it is not a softsand run folder)") +
                         "; choose another --out" + (marked ? " or pass --overwrite" : ""));
      if (!marked)
        throw InputError("--overwrite: " + dir.string() + " is not a softsand run folder (it has no " +
                         kRunFolderMarker + "); softsand replaces only folders it wrote. Choose another --out");
      for (const fs::path& in : inputs)
        if (!in.empty() && inside(in, dir))
          throw InputError("--overwrite: " + in.string() + ", an input of this run, lies in the folder " +
                           dir.string() + " that would be replaced; copy it elsewhere or choose another --out");
      kept = clear_run_outputs(dir, "");
    }
  }
  fs::create_directories(dir, ec);
  if (ec) throw IoError("cannot create output folder " + dir.string() + ": " + ec.message());
  write_file_atomic(dir / kRunFolderMarker,
                    std::string("This folder was written by softsand ") + version_string() +
                        ". `softsand run --overwrite` replaces only folders holding this file, and only the "
                        "files softsand writes in them.\n");
  return kept;
}

}  // namespace softsand::app
