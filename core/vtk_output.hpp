#pragma once
// VTK XML output for ParaView: particles and wall surfaces as PolyData (.vtp), lattice
// fields as ImageData (.vti), each series collected in a .pvd file with times in seconds.
// Binary appended data. Every value is checked to be finite before anything is written.
#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace softsand {

struct DataArray {
  std::string name;
  int components = 1;
  std::vector<double> values;  // components * count, interleaved
};

struct IntArray {
  std::string name;
  std::vector<std::int64_t> values;
};

// Points (and optionally triangles) with per-point arrays.
struct PolyData {
  std::vector<double> points;  // 3 * count
  std::vector<std::array<std::int64_t, 3>> triangles;
  std::vector<DataArray> point_data;
  std::vector<IntArray> point_ints;
};

// A regular grid of cells with per-cell arrays (x fastest).
struct ImageData {
  std::array<int, 3> cells{0, 0, 0};
  std::array<double, 3> origin{0, 0, 0};
  std::array<double, 3> spacing{1, 1, 1};
  std::vector<DataArray> cell_data;
  std::vector<IntArray> cell_ints;
};

// Throws InstabilityError naming the array and index of the first non-finite value.
void check_finite(const DataArray& a, const std::string& what);

void write_vtp(const std::filesystem::path& path, const PolyData& data);
void write_vti(const std::filesystem::path& path, const ImageData& data);

// A time series: add() records a file written for time t and rewrites the .pvd atomically.
class PvdSeries {
 public:
  PvdSeries() = default;
  PvdSeries(std::filesystem::path pvd_path);
  void add(double time_s, const std::string& file_relative_to_pvd);
  std::size_t size() const { return entries_.size(); }
  const std::filesystem::path& path() const { return path_; }

 private:
  void rewrite() const;
  std::filesystem::path path_;
  std::vector<std::pair<double, std::string>> entries_;
};

}  // namespace softsand
