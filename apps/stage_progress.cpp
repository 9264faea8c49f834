#include "apps/stage_progress.hpp"

namespace softsand::app {

void StageProgress::save(Checkpoint& ck) const {
  ck.put_scalar_int("stage/active", active ? 1 : 0);
  if (!active) return;
  ck.put_scalar_int("stage/index", stage);
  ck.put_scalar_int("stage/steps", steps);
  ck.put_scalar("stage/t0", t0);
  ck.put_scalar_int("stage/strain_wall", strain_wall);
  ck.put_scalar("stage/reference_height", h0);
  ck.put("stage/strain_origin", std::vector<double>{strain_origin.x(), strain_origin.y(), strain_origin.z()});
  ck.put_scalar("stage/peak_stress", peak.stress);
  ck.put_scalar("stage/strain_at_peak", peak.strain);
  ck.put_scalar("stage/peak_time", peak.time);
  ck.put_scalar_int("stage/peak_snapshot_pending", peak.snapshot_pending ? 1 : 0);
  ck.put_scalar("stage/broken_bond_fraction_at_peak", peak.broken_bond_fraction);
  ck.put("stage/rise_stress", peak.rise.stresses());
  ck.put("stage/rise_strain", peak.rise.strains());
  ck.put("stage/peak_section", peak.section);
  ck.put_scalar("stage/dt_min", dt_min);
  ck.put_scalar("stage/dt_max", dt_max);
  std::vector<double> flat;
  for (const auto& r : rows) flat.insert(flat.end(), r.begin(), r.end());
  ck.put("stage/rows", flat);
  ck.put_scalar_int("stage/row_width", rows.empty() ? 0 : static_cast<std::int64_t>(rows[0].size()));
  ck.put_text("stage/entry", entry.dump());
  std::vector<std::int64_t> ids;
  std::vector<double> from, to, start, duration;
  for (const auto& [id, r] : ramps) {
    ids.push_back(id);
    from.push_back(r.from);
    to.push_back(r.to);
    start.push_back(r.t0);
    duration.push_back(r.duration);
  }
  ck.put("stage/ramp_wall", ids);
  ck.put("stage/ramp_from", from);
  ck.put("stage/ramp_to", to);
  ck.put("stage/ramp_start", start);
  ck.put("stage/ramp_duration", duration);
  ck.put("stage/start_ids", start_ids);
  ck.put("stage/start_x", start_x);
}

void StageProgress::load(const Checkpoint& ck) {
  *this = StageProgress{};
  if (ck.scalar_int("stage/active") != 1) return;
  active = true;
  stage = ck.scalar_int("stage/index");
  steps = ck.scalar_int("stage/steps");
  t0 = ck.scalar("stage/t0");
  strain_wall = ck.scalar_int("stage/strain_wall");
  h0 = ck.scalar("stage/reference_height");
  const auto& o = ck.reals("stage/strain_origin");
  strain_origin = Vec3(o.at(0), o.at(1), o.at(2));
  peak.stress = ck.scalar("stage/peak_stress");
  peak.strain = ck.scalar("stage/strain_at_peak");
  peak.time = ck.scalar("stage/peak_time");
  peak.snapshot_pending = ck.scalar_int("stage/peak_snapshot_pending") == 1;
  peak.broken_bond_fraction = ck.scalar("stage/broken_bond_fraction_at_peak");
  if (ck.has("stage/rise_stress"))
    peak.rise.assign(ck.reals("stage/rise_stress"), ck.reals("stage/rise_strain"));
  else
    peak.rise_missing = true;
  if (ck.has("stage/peak_section")) peak.section = ck.reals("stage/peak_section");
  dt_min = ck.scalar("stage/dt_min");
  dt_max = ck.scalar("stage/dt_max");
  const auto& flat = ck.reals("stage/rows");
  const auto width = static_cast<std::size_t>(ck.scalar_int("stage/row_width"));
  for (std::size_t i = 0; width > 0 && i + width <= flat.size(); i += width)
    rows.emplace_back(flat.begin() + static_cast<std::ptrdiff_t>(i), flat.begin() + static_cast<std::ptrdiff_t>(i + width));
  entry = nlohmann::json::parse(ck.text("stage/entry"));
  const auto& ids = ck.ints("stage/ramp_wall");
  const auto &from = ck.reals("stage/ramp_from"), &to = ck.reals("stage/ramp_to"),
             &start = ck.reals("stage/ramp_start"), &duration = ck.reals("stage/ramp_duration");
  for (std::size_t i = 0; i < ids.size(); ++i) ramps[ids[i]] = ServoRamp{from.at(i), to.at(i), start.at(i), duration.at(i)};
  start_ids = ck.ints("stage/start_ids");
  start_x = ck.reals("stage/start_x");
}

}  // namespace softsand::app
