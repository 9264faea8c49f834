#pragma once
// The cost model of `softsand check`'s run-time estimate, measured on this machine kind.
namespace softsand::app::cost_model {

// One DEM grain-step of a UCS protocol on one thread, ns: ucs_small, seeds 1-3, binary
// 6202a3b, 1 thread each (docs/ucs/results.md): 91-97 ns of CPU per grain-step with either
// time step (e.g. 4.0e9 grain-steps in 390 s adaptive, 7.1e9 in 650 s automatic). The dense
// periodic pack of `softsand bench dem` costs more (about 140 ns on a quiet core): its every
// grain has ~4.7 touching contacts, where the compaction's loose pack has few.
inline constexpr double kDemNsPerGrainStep = 100.0;
// Speed-up per thread (1.8x on 2 threads).
inline constexpr double kParallelEfficiency = 0.9;
// Lattice cells (boundary cells included) updated per second per thread with PSM, the
// solid-fraction update and the force hand-over included: cases/heleshaw_paper.yaml's
// injection on 2 threads (2.1M cells, 5,800 grains, about half the cells covered) spent
// 42.9-49.4 ms a coupled step outside the DEM (two full runs, commits 2eb34f2 and d47e0cd,
// the first with the solid-fraction time of the second), i.e. 23.6-27.5e6 cells/s per thread.
inline constexpr double kLbmCellsPerSecond = 25e6;
// An inserted loose pack ends about this much denser after compaction (the grains a cut
// keeps: the cut's share of the insertion region times this).
inline constexpr double kCompaction = 2.2;

// How long a stage that ends when the pack is static runs (its expected, not its bounded,
// duration). Not derivable from the case: these are measured.
// A cemented pack with no wall far from its target comes to rest (kinetic energy per grain
// below 1e-12 J) in about this much simulated time, s: ucs_small's cementation 0.13 s, its
// relaxation after the cut 0.20 s, its seating 0.18-0.34 s, over the seeds of
// docs/ucs/results.md.
inline constexpr double kSettleTime = 0.15;
// Servo walls with far to travel cover it at about max_speed / this (they slow near their
// target): ucs_small's pistons compact 6.1 mm at max_speed 0.05 m/s in 0.164 s.
inline constexpr double kServoApproach = 1.3;
// Packing fraction a compacted pack reaches, for the pistons' travel (random close packing;
// ucs_small's pistons stop at 0.67 with its polydispersity and overlaps).
inline constexpr double kCompactedPacking = 0.64;

}  // namespace softsand::app::cost_model
