#pragma once
// `softsand export CASE.yaml --restart CHECKPOINT.h5 --out FILE.data`: the grains of a
// checkpoint as a LIGGGHTS data file, and its walls as a LIGGGHTS include file, so that
// another code can continue from the same state (docs/ucs/liggghts/).
#include "apps/cli.hpp"

namespace softsand::app {

// Writes FILE.data (dem/particle_io's writer: ids, types, diameters, densities, positions,
// velocities, angular velocities) and FILE.walls.in beside it (per named wall: its shape,
// point, normal and velocity as comments, and for a flat wall across a world axis a LIGGGHTS
// `variable wall_<name> equal <coordinate>`). Contact history is not exported: a data file
// has no place for it. Refuses (InputError) a checkpoint the case did not make, and existing
// output files unless --overwrite. Returns the exit code.
int export_checkpoint(const Options& o);

}  // namespace softsand::app
