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
};

// Returns false and fills `why` when no plot could be made.
bool write_png_plot(const std::filesystem::path& png, const PlotSpec& spec, std::string* why);

}  // namespace softsand::app
