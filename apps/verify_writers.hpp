#pragma once
// The writers of `softsand verify`: every file through core/fileio's atomic writer, every
// number through apps/text_format.hpp (fmtg: six significant digits).
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "apps/verify.hpp"

namespace softsand::app::verify {

// Numbers in verify's tables, CSV files and messages: six significant digits.
std::string fmtg(double v);

// What output_benchmark writes besides verify.json and the console table (the coupled drag
// study writes one table, CSV and plot for all its solid fractions instead).
struct OutputParts {
  bool md = true, csv = true, png = true;
};

// One benchmark: its section of summary.md, <name>.csv, <name>.png, its verify.json entry
// and the console table.
void output_benchmark(const std::filesystem::path& dir, const Benchmark& b, nlohmann::json& doc, std::string& md,
                      OutputParts parts = {});
// The drag study: one verify.json benchmark per solid fraction, and one table (signed
// error and wall time by solid fraction and resolution), CSV and plot for all of them.
void output_drag(const std::filesystem::path& dir, const std::vector<Benchmark>& bs, nlohmann::json& doc,
                 std::string& md);
// ten Cate settling: the benchmark, the trajectories (CSV) and the speed against time (PNG).
void output_settling(const std::filesystem::path& dir, const SettlingStudy& st, nlohmann::json& doc, std::string& md);
// The stiff-case verdicts: a table and the full reports.
void output_stiff(const std::vector<StiffVerdict>& vs, nlohmann::json& doc, std::string& md);
// The stability envelope: stability.csv, its summary by group and its verify.json entries.
void output_stability(const std::filesystem::path& dir, const std::vector<StabilityCase>& cases, nlohmann::json& doc,
                      std::string& md);

}  // namespace softsand::app::verify
