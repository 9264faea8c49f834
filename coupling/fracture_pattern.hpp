#pragma once
// Shape of a fluid-driven fracture in the Hele-Shaw slice: how far it reaches, how much of
// the circle around the inlet it covers, how branched it is, and how it fills the plane.
// The paper's second finding is about this shape (consolidated packs fracture in branched
// patterns, weak ones widen the borehole); its fracture area alone cannot tell the two apart.
//
// The opened region: the cells open after injection (fracture_area.hpp) that were not open
// before, in pieces of more than min_piece cells (smaller ones are grains jittering at the
// pore walls; the default is the fracture grid's cluster size), joined to what is left of the borehole they grew from (the open cluster of the
// slice before injection that holds the inlet's centre), keeping the pieces that touch the
// borehole. Pores that opened or widened elsewhere, and the open space outside the cell, are
// left out; a slice where nothing opened has an empty region (all measures zero).
//
// Measures, all on the slice grid (cells, x fastest):
//   tips, branches  from the skeleton of the region (Zhang & Suen 1984 thinning, then the
//                   simple cells of its diagonal staircases removed, so that it is one cell
//                   wide, 8-connected). A skeleton cell with one neighbour is a tip, one with
//                   three or more a junction (junction cells and their neighbours form one
//                   junction zone). Branches are the connected pieces left when the zones
//                   are taken out. Spurs - branches shorter than min_branch_cells between a
//                   tip and a zone - are the thinning's answer to the roughness of a thick
//                   arm, not fractures: they are removed before counting. A disc gives 1
//                   branch and 0 tips, a ring 1 and 0, a star of N >= 3 arms N and N.
//   radial_reach    largest centre distance of a region cell over the cell radius.
//   angular_coverage fraction of the 360 one-degree sectors around the centre that the
//                   region's cells farther than the inlet radius plus min_branch_cells
//                   overlap (each cell spans the angle of its width at its distance): 1 for
//                   a borehole widened all round, about the arms' angular width for fingers.
//   dimension       box-counting dimension: slope of log N(s) against log(1/s) over box sizes
//                   s = 1, 2, 4, ... up to a quarter of the region's extent (about 2 for a
//                   filled disc, 1 for a thin line; 0 when the region is too small to fit).
#include <cstdint>
#include <span>
#include <vector>

#include "core/types.hpp"
#include "coupling/fracture_area.hpp"

namespace softsand::coupling {

// Where the pattern is measured from, in slice cells (cell (i, j) has its centre at (i, j)).
struct PatternFrame {
  double centre_i = 0, centre_j = 0;  // inlet axis
  double inlet_radius = 0;            // cells (see angular_coverage)
  double cell_radius = 1;             // cells: the Hele-Shaw cell (the reach is relative to it)
  int min_branch_cells = 4;           // shorter spurs are removed (about half a grain)
};

struct FracturePattern {
  Index region_cells = 0;
  int branches = 0;
  int tips = 0;
  int junctions = 0;
  double radial_reach = 0;       // over PatternFrame::cell_radius
  double angular_coverage = 0;   // in [0, 1]
  double dimension = 0;          // box-counting; 0 if the region is too small
};

// Binary image helpers (value 1 = in the region), nx * ny cells, x fastest.
using Mask = std::vector<std::uint8_t>;

// The opened region of a measured slice pair (see above); (centre_i, centre_j) is the cell of
// the inlet's axis. Throws InputError on mismatched slices.
Mask opened_region(const FractureSlice& before, const FractureSlice& after, int centre_i, int centre_j,
                   int min_piece = 10);

// Zhang-Suen skeleton of a mask (1-cell wide, 8-connected, connectivity kept).
Mask skeleton(const Mask& m, int nx, int ny);

// All the measures of a mask. Throws InputError on a bad size or frame.
FracturePattern measure_pattern(const Mask& region, int nx, int ny, const PatternFrame& frame);

// Grains whose centre moved more than their diameter: x0[k], x[k], d[k] are one grain's start
// position, current position and diameter (aligned by the caller).
Index grains_displaced(std::span<const Vec3> x0, std::span<const Vec3> x, std::span<const double> d);

}  // namespace softsand::coupling
