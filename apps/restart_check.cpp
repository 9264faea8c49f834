#include "apps/restart_check.hpp"

#include "core/error.hpp"

#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

#include <set>
#include <vector>

namespace softsand::app {

namespace {

void flatten(const YAML::Node& n, const std::string& path, Fingerprint& out) {
  const auto key = [&](const std::string& k) { return path.empty() ? k : path + "." + k; };
  if (n.IsMap()) {
    for (const auto& kv : n) flatten(kv.second, key(kv.first.as<std::string>()), out);
  } else if (n.IsSequence()) {
    for (std::size_t i = 0; i < n.size(); ++i) flatten(n[i], key(std::to_string(i)), out);
    if (n.size() == 0) out[path] = "[]";
  } else if (n.IsScalar()) {
    out[path] = n.Scalar();
  } else {
    out[path] = "";
  }
}

std::vector<std::string> split(const std::string& key) {
  std::vector<std::string> parts;
  std::size_t a = 0;
  for (std::size_t b; (b = key.find('.', a)) != std::string::npos; a = b + 1) parts.push_back(key.substr(a, b - a));
  parts.push_back(key.substr(a));
  return parts;
}

bool safe_to_change(const std::vector<std::string>& p, std::size_t stages_begun, bool fluid_built) {
  static const std::set<std::string> stage_outputs = {"record_every", "vtk_every", "slice_every", "checkpoint"};
  if (p[0] == "stages" && p.size() >= 2) {
    const std::size_t k = std::stoul(p[1]);
    return k >= stages_begun || (p.size() == 3 && stage_outputs.count(p[2]));
  }
  if (p[0] == "time" && p.size() == 2) return p[1] == "max_overlap_ratio" || p[1] == "watchdog_every";
  if (p[0] == "fluid") return !fluid_built || (p.size() == 2 && p[1] == "check_every");
  return false;
}

}  // namespace

Fingerprint state_fingerprint(const std::string& resolved_yaml, std::size_t next_stage, bool stage_active,
                              bool fluid_built) {
  Fingerprint all;
  flatten(YAML::Load(resolved_yaml), "", all);
  const std::size_t begun = next_stage + (stage_active ? 1 : 0);
  Fingerprint f;
  for (auto& [k, v] : all)
    if (!safe_to_change(split(k), begun, fluid_built)) f.emplace(k, std::move(v));
  return f;
}

namespace {
Fingerprint fingerprint_for(const Checkpoint& ck, const std::string& resolved_yaml) {
  return state_fingerprint(resolved_yaml, static_cast<std::size_t>(ck.scalar_int("stage_index")),
                           ck.scalar_int("stage/active") == 1, ck.scalar_int("fluid/active") == 1);
}
}  // namespace

void put_fingerprint(Checkpoint& ck, const std::string& resolved_yaml) {
  ck.put_text("fingerprint", nlohmann::json(fingerprint_for(ck, resolved_yaml)).dump());
}

void check_fingerprint(const Checkpoint& ck, const std::string& ck_file, const std::string& resolved_yaml) {
  if (!ck.has("fingerprint"))
    throw InputError("--restart " + ck_file +
                     ": the checkpoint has no fingerprint of its case (written by an older softsand); it cannot be "
                     "checked against this case, rerun from the start");
  const Fingerprint then = nlohmann::json::parse(ck.text("fingerprint")).get<Fingerprint>();
  const Fingerprint now = fingerprint_for(ck, resolved_yaml);
  std::string diff;
  int count = 0;
  auto note = [&](const std::string& key, const std::string& a, const std::string& b) {
    if (++count <= 12) diff += "\n  " + key + ": " + a + " in the checkpoint, " + b + " now";
  };
  for (const auto& [k, v] : then) {
    auto it = now.find(k);
    if (it == now.end()) note(k, "'" + v + "'", "absent");
    else if (it->second != v) note(k, "'" + v + "'", "'" + it->second + "'");
  }
  for (const auto& [k, v] : now)
    if (!then.count(k)) note(k, "absent", "'" + v + "'");
  if (count == 0) return;
  if (count > 12) diff += "\n  ... and " + std::to_string(count - 12) + " more";
  throw InputError("--restart " + ck_file + ": the case differs from the one the checkpoint was made with in " +
                   std::to_string(count) + " key(s) its state depends on:" + diff +
                   "\n(a restart may change only the stages not yet begun, output intervals and watchdogs; see "
                   "README, Restarting)");
}

}  // namespace softsand::app
