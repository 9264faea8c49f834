#pragma once
// What a running scene needs from the run: its folder, the summary being built, and the
// VTK series it appends to.
#include "core/vtk_output.hpp"

#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <string>

namespace softsand::app {

struct RunContext {
  std::filesystem::path dir;          // run folder
  nlohmann::json* summary = nullptr;  // summary.json under construction
  std::map<std::string, PvdSeries> series;
  int threads = 1;
  bool dry = false;  // check only: build nothing heavy, write nothing

  PvdSeries& pvd(const std::string& name) {
    auto it = series.find(name);
    if (it == series.end()) it = series.emplace(name, PvdSeries(dir / (name + ".pvd"))).first;
    return it->second;
  }
  // Writes the summary so far (atomically); called after every stage.
  void flush_summary() const;
};

}  // namespace softsand::app
