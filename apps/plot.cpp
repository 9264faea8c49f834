#include "apps/plot.hpp"

#include "core/fileio.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>

namespace softsand::app {

namespace fs = std::filesystem;

namespace {
// Quotes a text for a gnuplot string literal (a line break becomes gnuplot's \n).
std::string gq(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '\n') {
      out += "\\n";
      continue;
    }
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

bool gnuplot_installed(std::string* why) {
  if (std::system("command -v gnuplot >/dev/null 2>&1") == 0) return true;
  if (why) *why = "gnuplot is not installed (apt-get install gnuplot-nox); no PNG written";
  return false;
}

// Runs a gnuplot script that writes `tmp_png`; moves it to `png` on success.
bool run_gnuplot(const std::string& script, const fs::path& tmp_png, const fs::path& png, std::string* why) {
  FILE* gp = popen("gnuplot 2>/dev/null", "w");
  bool ok = gp != nullptr;
  if (gp) {
    ok = std::fputs(script.c_str(), gp) >= 0;
    ok = (pclose(gp) == 0) && ok;
  }
  std::error_code ec;
  if (!ok || !fs::exists(tmp_png)) {
    fs::remove(tmp_png, ec);
    if (why) *why = "gnuplot failed to draw " + png.string();
    return false;
  }
  commit_file(tmp_png, png);
  return true;
}
}  // namespace

bool write_png_plot(const fs::path& png, const PlotSpec& spec, std::string* why) {
  if (!gnuplot_installed(why)) return false;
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
  script += "set grid\nset key " + spec.key + " box opaque\n";
  if (spec.logx) script += "set logscale x\n";
  if (spec.logy) script += "set logscale y\n";
  script += "plot ";
  for (std::size_t k = 0; k < spec.series.size(); ++k) {
    script += (k ? ", " : "") + gq(data.string()) + " index " + std::to_string(k) + " using 1:2 with " +
              spec.series[k].style + " lw 2 title " + gq(spec.series[k].title);
  }
  script += "\n";
  const bool ok = run_gnuplot(script, tmp_png, png, why);
  std::error_code ec;
  fs::remove(data, ec);
  return ok;
}

bool write_png_discs(const fs::path& png, const DiscMapSpec& spec, std::string* why) {
  if (!gnuplot_installed(why)) return false;
  const fs::path data = temporary_name(png.parent_path() / (png.stem().string() + ".dat"));
  const fs::path tmp_png = temporary_name(png);
  {
    std::ofstream out(data);
    const std::size_t n = std::min({spec.x.size(), spec.y.size(), spec.radius.size(), spec.value.size()});
    for (std::size_t i = 0; i < n; ++i)
      if (std::isfinite(spec.x[i]) && std::isfinite(spec.y[i]) && std::isfinite(spec.value[i]))
        out << spec.x[i] << " " << spec.y[i] << " " << spec.radius[i] << " " << spec.value[i] << "\n";
    if (n == 0) out << "0 0 0 0\n";  // an empty section still draws its frame
  }
  std::string script = "set terminal pngcairo size 640,900 noenhanced font 'Sans,11'\n";
  script += "set output " + gq(tmp_png.string()) + "\n";
  script += "set title " + gq(spec.title) + "\nset xlabel " + gq(spec.xlabel) + "\nset ylabel " + gq(spec.ylabel) + "\n";
  script += "set size ratio -1\nset cblabel " + gq(spec.value_label) + "\n";
  script += "set cbrange [" + std::to_string(spec.value_min) + ":" + std::to_string(spec.value_max) + "]\n";
  script += "set palette defined (0 '#d9d9d9', 0.25 '#fdd49e', 0.5 '#fc8d59', 1 '#7f0000')\nunset key\n";
  script += "plot " + gq(data.string()) + " using 1:2:3:4 with circles lc palette fs solid 0.9 noborder\n";
  const bool ok = run_gnuplot(script, tmp_png, png, why);
  std::error_code ec;
  fs::remove(data, ec);
  return ok;
}

bool write_png_montage(const fs::path& png, const MontageSpec& spec, std::string* why) {
  if (spec.rows < 1 || spec.cols < 1 || spec.tiles.size() != std::size_t(spec.rows) * std::size_t(spec.cols)) {
    if (why) *why = "montage " + png.string() + ": the tiles do not fill the grid";
    return false;
  }
  if (!gnuplot_installed(why)) return false;
  const fs::path tmp_png = temporary_name(png);
  const int w = spec.cols * spec.tile_pixels + 120, h = spec.rows * (spec.tile_pixels + 60) + 60;
  std::string script = "set terminal pngcairo size " + std::to_string(w) + "," + std::to_string(h) +
                       " noenhanced font 'Sans,10'\n";
  script += "set output " + gq(tmp_png.string()) + "\n";
  script += "set multiplot layout " + std::to_string(spec.rows) + "," + std::to_string(spec.cols) + " title " +
            gq(spec.title) + " font 'Sans,13'\n";
  script += "unset key\nunset tics\nunset border\nset size ratio -1\n";
  for (int r = 0; r < spec.rows; ++r)
    for (int c = 0; c < spec.cols; ++c) {
      const MontageTile& t = spec.tiles[std::size_t(r) * std::size_t(spec.cols) + std::size_t(c)];
      script += "set title " + gq(t.title) + "\nset xlabel " + gq(t.caption) + "\n";
      script += "set ylabel " + gq(c == 0 && std::size_t(r) < spec.row_labels.size() ? spec.row_labels[std::size_t(r)] : "") +
                "\n";
      std::error_code ec;
      if (!t.image.empty() && fs::is_regular_file(t.image, ec)) {
        script += "set autoscale xy\nplot " + gq(t.image.string()) + " binary filetype=png with rgbimage\n";
      } else {
        script += "set xrange [0:1]\nset yrange [0:1]\nset label 1 'no result' at 0.5,0.5 center\n"
                  "plot 2 notitle\nunset label 1\n";
      }
    }
  script += "unset multiplot\n";
  return run_gnuplot(script, tmp_png, png, why);
}

}  // namespace softsand::app
