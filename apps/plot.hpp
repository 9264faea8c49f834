#pragma once
// PNG plots through Debian's gnuplot (pngcairo). Figures have axes with units and a legend.
// Without gnuplot, no PNG is written and the caller is told why (the data stay in CSV).
#include <filesystem>
#include <string>
#include <vector>

namespace softsand::app {

struct PlotSeries {
  std::string title;
  std::vector<double> x, y;
  std::string style = "lines";  // gnuplot style: lines, points, linespoints
};

struct PlotSpec {
  std::string title, xlabel, ylabel;
  bool logx = false, logy = false;
  std::vector<PlotSeries> series;
  std::string key = "top left";  // where gnuplot puts the legend ("below": under the frame)
};

// Returns false and fills `why` when no plot could be made.
bool write_png_plot(const std::filesystem::path& png, const PlotSpec& spec, std::string* why);

}  // namespace softsand::app

namespace softsand::app {

// A grid of images (the fracture patterns of a sweep) with a title over each tile and a
// caption under it, and a label at the left of each row. A tile without an image (a run
// that failed) shows its caption on an empty tile.
struct MontageTile {
  std::filesystem::path image;  // PNG; empty or missing: an empty tile
  std::string title, caption;
};
struct MontageSpec {
  std::string title;
  int rows = 0, cols = 0;
  std::vector<MontageTile> tiles;       // row-major, rows * cols
  std::vector<std::string> row_labels;  // one per row
  int tile_pixels = 300;
};
bool write_png_montage(const std::filesystem::path& png, const MontageSpec& spec, std::string* why);

// Discs coloured by a value on a fixed colour range (a section through a sample: grains as
// circles of their radius, coloured by their damage), equal axis scales.
struct DiscMapSpec {
  std::string title, xlabel, ylabel, value_label;
  std::vector<double> x, y, radius, value;
  double value_min = 0, value_max = 1;
};
bool write_png_discs(const std::filesystem::path& png, const DiscMapSpec& spec, std::string* why);

}  // namespace softsand::app
