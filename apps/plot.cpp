#include "apps/plot.hpp"

#include "core/fileio.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>

namespace softsand::app {

namespace fs = std::filesystem;

namespace {
// Quotes a text for a gnuplot string literal.
std::string gq(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}
}  // namespace

bool write_png_plot(const fs::path& png, const PlotSpec& spec, std::string* why) {
  if (std::system("command -v gnuplot >/dev/null 2>&1") != 0) {
    if (why) *why = "gnuplot is not installed (apt-get install gnuplot-nox); no PNG written";
    return false;
  }
  const fs::path data = temporary_name(png.parent_path() / (png.stem().string() + ".dat"));
  const fs::path tmp_png = temporary_name(png);
  {
    std::ofstream out(data);
    for (const PlotSeries& s : spec.series) {
      for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
        if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
        if ((spec.logx && s.x[i] <= 0) || (spec.logy && s.y[i] <= 0)) continue;
        out << s.x[i] << " " << s.y[i] << "\n";
      }
      out << "\n\n";  // next gnuplot index
    }
  }
  std::string script = "set terminal pngcairo size 960,640 noenhanced font 'Sans,12'\n";
  script += "set output " + gq(tmp_png.string()) + "\n";
  script += "set title " + gq(spec.title) + "\nset xlabel " + gq(spec.xlabel) + "\nset ylabel " + gq(spec.ylabel) + "\n";
  script += "set grid\nset key top left box opaque\n";
  if (spec.logx) script += "set logscale x\n";
  if (spec.logy) script += "set logscale y\n";
  script += "plot ";
  for (std::size_t k = 0; k < spec.series.size(); ++k) {
    script += (k ? ", " : "") + gq(data.string()) + " index " + std::to_string(k) + " using 1:2 with " +
              spec.series[k].style + " lw 2 title " + gq(spec.series[k].title);
  }
  script += "\n";
  FILE* gp = popen("gnuplot 2>/dev/null", "w");
  bool ok = gp != nullptr;
  if (gp) {
    ok = std::fputs(script.c_str(), gp) >= 0;
    ok = (pclose(gp) == 0) && ok;
  }
  std::error_code ec;
  fs::remove(data, ec);
  if (!ok || !fs::exists(tmp_png)) {
    fs::remove(tmp_png, ec);
    if (why) *why = "gnuplot failed to draw " + png.string();
    return false;
  }
  commit_file(tmp_png, png);
  return true;
}

}  // namespace softsand::app
