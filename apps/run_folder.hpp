#pragma once
// The run folder: softsand writes a marker file into every folder it creates for a run (or
// a sweep), and `--overwrite` replaces only folders holding that marker, and only the files
// softsand writes there. Anything else (a user's notes, a case file, a folder of results
// not made by softsand) is never deleted, and an input of the run (the restart checkpoint,
// the case file) inside the folder makes the overwrite refuse.
#include <filesystem>
#include <string>
#include <vector>

namespace softsand::app {

// Name of the marker file in every run folder.
inline constexpr const char* kRunFolderMarker = "softsand_run.txt";

// Whether `filename` (no folder) is a name softsand writes into a run or sweep folder
// (including the temporary names of a write cut short).
bool is_run_output(const std::string& filename);

// Creates the run folder `dir` and its marker. An existing non-empty folder is refused
// (InputError) unless `overwrite` is set; with it, a folder without the marker or one that
// holds one of `inputs` is refused too, and otherwise the files softsand wrote are removed
// (also in marked sub-folders: a sweep's runs). Returns the entries it left in place
// because softsand did not write them.
std::vector<std::string> prepare_run_folder(const std::filesystem::path& dir, bool overwrite,
                                            const std::vector<std::filesystem::path>& inputs = {});

}  // namespace softsand::app
