#include "apps/cli.hpp"

#include "core/error.hpp"

#include <algorithm>
#include <charconv>
#include <cstdlib>
#include <thread>

namespace softsand::app {

std::string help_text(const std::string& topic) {
  if (topic == "run")
    return R"(usage: softsand run CASE.yaml [--out DIR] [--overwrite] [--threads N]
                    [--set path.to.key=value ...] [--restart CHECKPOINT.h5]
                    [--until-stage NAME]

Runs every stage of the case. The run folder (default runs/<case name>, or the first free
runs/<case name>-N) receives: case.resolved.yaml (every default filled in, with version,
commit, threads and seed), log.txt, summary.json, CSV time series per stage, VTK series
(.pvd) for ParaView and an HDF5 checkpoint after each stage. An existing non-empty --out is
refused unless --overwrite is given, which replaces only a softsand run folder (it holds
softsand_run.txt) and only the files softsand wrote there, never an input of the run.
--restart continues from a checkpoint of the same case (written by a stage or on
SIGINT/SIGTERM), bit for bit; a case that differs in a key the checkpoint's state depends on
is refused, naming the keys (stages not yet begun, output intervals and watchdogs may
change; see README, Restarting). --until-stage NAME stops after stage NAME (its checkpoint
can start several continuations).
)";
  if (topic == "verify")
    return R"(usage: softsand verify [--quick] [--out DIR] [--only NAME] [--fluid-precision double|single]

The verification suite: error against wall time for references with known answers (Hertz
impact over time steps, cohesive pair equilibrium, Poiseuille and Taylor-Green over
resolutions; the coupled studies: drag on a simple cubic array against Zick & Homsy over
solid fractions and 6-16 cells per diameter, permeability against Kozeny-Carman, the
settling sphere of ten Cate et al. 2002, and the verdict on the paper's stiff 0.1 cP fluid)
with the observed order of convergence, and the stability envelope (stiff,
strongly damped, strongly cohesive, fast DEM cases; lattice tau down to 0.5 + 1e-5 and Mach
up to 0.3): every run must be stable or stopped by the watchdog, never silently wrong.
Writes per benchmark a CSV and a PNG of error against wall time, stability.csv, verify.json
and summary.md into DIR (default runs/verify). --only takes a benchmark name or prefix
(hertz_impact, cohesive_pair, poiseuille, taylor_green, coupled or coupled_drag,
coupled_permeability, coupled_settling, coupled_stiff, stability_dem, stability_lbm).
--fluid-precision single runs Poiseuille, Taylor-Green, the drag table and the settling
sphere with the populations stored in single precision (fluid.precision: single; default
double), to compare their figures with double's.
Exit code 1 when an order misses its expected value or a silent failure was found.
)";
  if (topic == "sweep")
    return R"(usage: softsand sweep SWEEP.yaml [--out DIR] [--overwrite | --resume] [--threads N]
                      [--set path.to.key=value ...]

Runs a case over two lists of values; the sweep file says which study (--set changes a key
of the swept case for every run, e.g. the loading speed of a UCS study):
* `lateral_force` and `cohesion` (the paper's UCS against Ch*Phi_c study): the leading
  `shared_stages` stages run once per force and every cohesion continues from their
  checkpoint. Writes sweep.csv (F_lat, Ch, phi, z_c, Phi_c, Sigma, UCS, strain at peak,
  status), sweep.json with the fitted power law UCS = a (Ch Phi_c)^b, and the plots
  ucs_vs_ch.png and ucs_vs_ch_phic.png.
* `cohesion` and `inlet_pressure` (the paper's fluid-driven fracture study): one
  preparation per cohesion (the leading `shared_stages` stages; with `equal_sigma`, the
  piston force is tuned per cohesion until the pack's Sigma is the target), every inlet
  pressure continues from its checkpoint. Writes sweep.csv (Ch, F_lat, Sigma, p_i, p_i/Sigma,
  fracture area and pattern measures, flow), sweep.json, fracture_montage.png (the fracture
  patterns, pressure increasing left to right, cohesion top to bottom) and a plot of each
  measure against p_i/Sigma (and against the UCS, with `ucs_fit`).
Each run keeps its own folder. --resume continues an interrupted sweep in its --out folder:
finished runs are kept, the others run again from their preparation.
Exit code 0 only when every run gave a result; otherwise the failed runs are named and the
code is 3 when one became unstable, else 2 (130 when interrupted).
)";
  if (topic == "check")
    return R"(usage: softsand check CASE.yaml [--set path.to.key=value ...]

Validates the case and prints what a run will do: materials and derived contact constants,
time step against the Rayleigh and Hertz times and the damped multi-contact stability limit,
number of grains, memory estimate, stages with their step counts and a rough run time on
this machine. Nothing is written.
)";
  if (topic == "bench")
    return R"(usage: softsand bench dem|lbm|coupled [--json] [--particles N]

Timed benchmarks (not tests). `dem`: a dense cohesive packing of 20,000 spheres; particle-
steps per second at 1 and 2 threads, bytes per particle, and LIGGGHTS on the same packing
when Debian's liggghts is installed. `lbm`: MLUPS on a 128^3 periodic box against the memory
bandwidth roofline measured in the same run, and Palabos when libplb-dev is installed.
`coupled`: a dense fixed packing of 2,000 spheres at 8 cells per diameter with pressure-
driven flow: the coupled step split into LBM+PSM, solid fraction, forces and DEM, and the
overhead against the pure LBM step on the same lattice.
--particles N (dem only): the 20,000-sphere packing tiled periodically to about N grains
(a multiple of 20,000; e.g. 5e5), with fewer timed steps for the same work per run.
--json prints the figures as one JSON object.
)";
  if (topic == "export")
    return R"(usage: softsand export CASE.yaml --restart CHECKPOINT.h5 --out FILE.data [--overwrite] [--set key=value ...]

Writes the grains of a checkpoint of CASE as a LIGGGHTS data file (atom_style granular:
1-based ids and types, diameters, densities, positions, velocities, angular velocities, at
17 digits), and its walls beside it as FILE.walls.in, a LIGGGHTS include file: each wall's
shape, point, normal and velocity as comments, and for a flat wall across a world axis
`variable wall_<name> equal <coordinate>`. The checkpoint is checked against the case as for
`run --restart`. Contact history (tangential springs) is not exported. Existing files are
refused unless --overwrite. Example (docs/ucs/liggghts/README.md):
  softsand export runs/ucs_small/case.resolved.yaml --restart runs/ucs_small/checkpoint_seat.h5 --out core.data
)";
  if (topic == "keys")
    return R"(usage: softsand keys CASE.yaml [CASE.yaml ...]

Loads the cases and prints the reference of every case-file key the loaders read, as
Markdown (docs/case_reference.md is generated this way from cases/*.yaml).
)";
  return R"(softsand - DEM and lattice-Boltzmann simulation of weakly cemented sand

usage: softsand <command> [options]

commands:
  run CASE.yaml      run a case (see softsand run --help)
  check CASE.yaml    validate a case and print what a run would do
  sweep SWEEP.yaml   run a case over lateral forces and cohesions; UCS against Ch*Phi_c
  verify [--quick]   error against run time, observed orders, stability envelope
  bench dem|lbm|coupled  timed benchmarks against peers and physical limits
  keys CASE.yaml...  print the case-file key reference
  export CASE.yaml --restart CK.h5 --out FILE.data  a checkpoint's grains and walls for LIGGGHTS
  --version          program version and git commit
  --help             this text; `softsand <command> --help` for one command

exit codes:
  0 success; 2 invalid input (case file, command line); 3 numerical instability detected
  (the message names the particle or cell, step, likely cause and remedy); 4 I/O failure;
  130 interrupted by SIGINT/SIGTERM (a checkpoint was written first; during setup the run
  ends at once with nothing to continue);
  1 internal error: a bug in softsand (please report it with the case file)
)";
}

Options parse_command_line(int argc, char** argv) {
  Options o;
  std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty()) {
    o.command = "help";
    return o;
  }
  std::size_t i = 0;
  const std::string first = args[0];
  if (first == "--help" || first == "-h" || first == "help") {
    o.command = "help";
    if (args.size() > 1) o.positional.push_back(args[1]);
    return o;
  }
  if (first == "--version") {
    o.command = "version";
    return o;
  }
  if (first != "run" && first != "check" && first != "bench" && first != "keys" && first != "sweep" &&
      first != "verify" && first != "export")
    throw InputError("unknown command '" + first + "'; try softsand --help");
  o.command = first;
  ++i;
  auto value = [&](const std::string& flag) -> std::string {
    if (i + 1 >= args.size()) throw InputError(flag + " needs a value; see softsand " + o.command + " --help");
    return args[++i];
  };
  for (; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "--help" || a == "-h") {
      o.positional = {o.command};
      o.command = "help";
      return o;
    } else if (a == "--out") {
      o.out_dir = value(a);
    } else if (a == "--only") {
      o.positional.push_back(value(a));
    } else if (a == "--until-stage") {
      o.until_stage = value(a);
    } else if (a == "--restart") {
      o.restart = value(a);
    } else if (a == "--set") {
      o.overrides.push_back(value(a));
    } else if (a.rfind("--set=", 0) == 0) {
      o.overrides.push_back(a.substr(6));
    } else if (a == "--threads") {
      const std::string v = value(a);
      auto [p, ec] = std::from_chars(v.data(), v.data() + v.size(), o.threads);
      // More threads than 4 per core (at least 64) only adds overhead: refused as a typo.
      const int max_threads = std::max(64, 4 * static_cast<int>(std::thread::hardware_concurrency()));
      if (ec != std::errc{} || p != v.data() + v.size() || o.threads < 1 || o.threads > max_threads)
        throw InputError("--threads needs an integer in [1, " + std::to_string(max_threads) +
                         "] on this machine (at most 4 per core, at least 64), got '" + v + "'");
    } else if (a == "--overwrite") {
      o.overwrite = true;
    } else if (a == "--resume") {
      if (o.command != "sweep") throw InputError("--resume is an option of softsand sweep only");
      o.resume = true;
    } else if (a == "--json") {
      o.json = true;
    } else if (a == "--particles") {
      if (o.command != "bench") throw InputError("--particles is an option of softsand bench dem only");
      const std::string v = value(a);
      char* end = nullptr;
      o.particles = std::strtod(v.c_str(), &end);
      if (end != v.c_str() + v.size() || !(o.particles >= 1e3) || !(o.particles <= 2e7))
        throw InputError("--particles needs a number of grains in [1e3, 2e7] (e.g. 5e5), got '" + v + "'");
    } else if (a == "--quick") {
      o.quick = true;
    } else if (a == "--fluid-precision") {
      if (o.command != "verify") throw InputError("--fluid-precision is an option of softsand verify only");
      const std::string v = value(a);
      if (v != "double" && v != "single")
        throw InputError("--fluid-precision takes double or single, got '" + v + "'");
      o.fluid_single = v == "single";
    } else if (!a.empty() && a[0] == '-') {
      throw InputError("unknown option '" + a + "' for softsand " + o.command + "; see softsand " + o.command +
                       " --help");
    } else {
      o.positional.push_back(a);
    }
  }
  if (o.command == "run" || o.command == "check" || o.command == "sweep" || o.command == "export") {
    if (o.positional.size() != 1)
      throw InputError("softsand " + o.command + " needs exactly one case file; see softsand " + o.command + " --help");
    o.case_file = o.positional[0];
  }
  if (o.command == "keys" && o.positional.empty()) throw InputError("softsand keys needs at least one case file");
  if (o.command == "bench" && (o.positional.size() != 1 || (o.positional[0] != "dem" && o.positional[0] != "lbm" &&
                                                          o.positional[0] != "coupled")))
    throw InputError("softsand bench needs one target: dem, lbm or coupled");
  return o;
}

}  // namespace softsand::app
