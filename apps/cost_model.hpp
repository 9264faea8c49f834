#pragma once
// The cost model of `softsand check`'s run-time estimate, measured on this machine kind.
namespace softsand::app::cost_model {

// One DEM grain-step of a dense cohesive pack on one thread, ns (`softsand bench dem`:
// about 7e6 grain-steps/s on one core).
inline constexpr double kDemNsPerGrainStep = 150.0;
// Speed-up per thread (1.8x on 2 threads).
inline constexpr double kParallelEfficiency = 0.9;
// Lattice cells (boundary cells included) updated per second per thread with PSM, from the
// CPU time of cases/heleshaw_small.yaml (53 ms of CPU per coupled step on 819k cells, 1,500
// grains, 3 DEM sub-steps).
inline constexpr double kLbmCellsPerSecond = 15e6;
// An inserted loose pack ends about this much denser after compaction (the grains a cut
// keeps: the cut's share of the insertion region times this).
inline constexpr double kCompaction = 2.2;

}  // namespace softsand::app::cost_model
