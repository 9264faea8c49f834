// `softsand export`: a checkpoint's grains and walls for LIGGGHTS (apps/export.hpp).
#include "apps/export.hpp"

#include "apps/dem_case.hpp"
#include "apps/dem_scene.hpp"
#include "apps/restart_check.hpp"
#include "core/checkpoint.hpp"
#include "core/config.hpp"
#include "core/error.hpp"
#include "dem/particle_io.hpp"
#include "dem/wall.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

namespace softsand::app {

namespace fs = std::filesystem;

namespace {

const char* shape_name(dem::WallShape s) {
  switch (s) {
    case dem::WallShape::plane: return "plane";
    case dem::WallShape::rectangle: return "rectangle";
    case dem::WallShape::cylinder: return "cylinder";
  }
  return "?";
}

std::string vec(const Vec3& v) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "%.17g %.17g %.17g", v.x(), v.y(), v.z());
  return buf;
}

// The walls of the scene, one block per name of the case, in the case's order.
void write_walls(const fs::path& path, DemScene& scene, const std::string& checkpoint) {
  std::ofstream f(path);
  if (!f) throw IoError("cannot write " + path.string());
  f.precision(17);
  const dem::DemSystem& s = scene.system();
  f << "# The walls of " << checkpoint << " at t = " << s.time() << " s (step " << s.step_count()
    << "), written by softsand export.\n# A flat wall across a world axis gives `variable wall_<name> equal "
       "<coordinate along that axis, m>`;\n# the normals point towards the grains.\n";
  for (const WallSpec& spec : scene.spec().walls) {
    const std::vector<Index> ids = scene.wall_group(spec.name);
    if (ids.empty()) {
      f << "# wall " << spec.name << ": removed before this checkpoint\n";
      continue;
    }
    for (Index id : ids) {
      const dem::Wall& w = s.wall(id);
      f << "# wall " << spec.name << " (id " << id << "): " << shape_name(w.shape) << ", point " << vec(w.origin)
        << ", normal " << vec(w.normal) << ", velocity " << vec(w.velocity) << "\n";
    }
    const dem::Wall& first = s.wall(ids[0]);
    int axis = 0;
    const Real along = first.normal.cwiseAbs().maxCoeff(&axis);
    if (ids.size() == 1 && first.shape != dem::WallShape::cylinder && along == 1.0)
      f << "variable wall_" << spec.name << " equal " << first.origin[axis] << "\n";
  }
  if (!f) throw IoError("error writing " + path.string());
}

}  // namespace

int export_checkpoint(const Options& o) {
  if (o.restart.empty()) throw InputError("softsand export needs --restart CHECKPOINT.h5; see softsand export --help");
  if (o.out_dir.empty()) throw InputError("softsand export needs --out FILE.data; see softsand export --help");
  const fs::path data = o.out_dir;
  if (data.extension() != ".data")
    throw InputError("softsand export: --out " + data.string() + " must name a file ending in .data");
  const fs::path walls = fs::path(data).replace_extension(".walls.in");
  for (const fs::path& p : {data, walls})
    if (fs::exists(p) && !o.overwrite)
      throw InputError("softsand export: " + p.string() + " exists; give --overwrite to replace it");

  CaseFile file = CaseFile::load(o.case_file, o.overrides);
  DemScene scene(load_dem_case(file.root()));
  const Checkpoint ck = Checkpoint::load(o.restart);
  if (!ck.has("checkpoint_format") || ck.scalar_int("checkpoint_format") != DemScene::kCheckpointFormat)
    throw InputError("--restart " + o.restart + ": not a checkpoint of format " +
                     std::to_string(DemScene::kCheckpointFormat));
  if (ck.text("case_name") != scene.spec().name)
    throw InputError("--restart " + o.restart + ": the checkpoint is of case '" + ck.text("case_name") + "', not '" +
                     scene.spec().name + "'");
  check_fingerprint(ck, o.restart, file.resolved_yaml());
  scene.load(ck);

  if (data.has_parent_path()) fs::create_directories(data.parent_path());
  dem::write_liggghts_data(data.string(), scene.system(), "softsand export of " + o.restart);
  write_walls(walls, scene, o.restart);
  std::printf("%zu grains at t = %.17g s -> %s; walls -> %s\n", scene.system().particles().size(),
              scene.system().time(), data.string().c_str(), walls.string().c_str());
  return 0;
}

}  // namespace softsand::app
