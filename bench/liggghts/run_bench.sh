#!/usr/bin/env bash
# Times LIGGGHTS 3.8 on a packing written by `softsand bench dem` (or by make_test_packing.in).
# Usage: bench/liggghts/run_bench.sh DATAFILE NRANKS [WARM STEPS [REPS]]
#   DATAFILE  LIGGGHTS data file (atom_style granular, one atom type, periodic box)
#   NRANKS    MPI ranks (1: plain serial run; >1: mpirun -np NRANKS)
#   WARM      untimed warm-up steps (default 1000), STEPS timed steps (default 2000)
#   REPS      timed runs of STEPS steps each, one after the other (default 1); the fastest counts
# Prints on stdout one line:  particle_steps_per_s=<value>
# computed as atoms * STEPS / (LIGGGHTS' own "Loop time" of the timed run; with REPS > 1 the
# shortest of them, which is the least disturbed by other load on a shared machine). Everything else
# (the LIGGGHTS log) goes to stderr only when it fails, or always with RUN_BENCH_VERBOSE=1.
# Exit codes: 0 ok, 2 usage, 3 LIGGGHTS (or mpirun for NRANKS>1) not installed, 1 run failed.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
if [ $# -lt 2 ]; then
  echo "usage: $0 DATAFILE NRANKS [WARM STEPS [REPS]]" >&2
  exit 2
fi
data="$1"; nranks="$2"; warm="${3:-1000}"; steps="${4:-2000}"; reps="${5:-1}"
lig="${LIGGGHTS:-liggghts}"
[ -r "$data" ] || { echo "run_bench.sh: cannot read data file '$data'" >&2; exit 2; }
for v in "$nranks" "$steps" "$reps"; do
  case "$v" in ''|*[!0-9]*|0) echo "run_bench.sh: NRANKS, STEPS and REPS must be positive integers" >&2; exit 2;; esac
done
case "$warm" in ''|*[!0-9]*) echo "run_bench.sh: WARM must be a non-negative integer" >&2; exit 2;; esac
command -v "$lig" >/dev/null || { echo "run_bench.sh: '$lig' not found (Debian: apt-get install -y liggghts)" >&2; exit 3; }

data_abs="$(cd "$(dirname "$data")" && pwd)/$(basename "$data")"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

cmd=("$lig" -in "$here/bench_dem.in" -log none -echo none
     -var data "$data_abs" -var warm "$warm" -var steps "$steps" -var reps "$reps")
if [ "$nranks" -gt 1 ]; then
  command -v mpirun >/dev/null || { echo "run_bench.sh: mpirun not found" >&2; exit 3; }
  mpi=(mpirun -np "$nranks")
  # Debian's OpenMPI refuses root without this, and needs --oversubscribe when the
  # requested ranks exceed the slots it detects.
  [ "$(id -u)" = 0 ] && mpi+=(--allow-run-as-root)
  mpi+=(--oversubscribe --bind-to none)
  export OMPI_MCA_btl_vader_single_copy_mechanism=none   # containers without CMA/ptrace
  # a waiting rank yields its core instead of spinning: on a shared, busy machine a spinning
  # rank starves its partner (measured: 2-rank LIGGGHTS 0.56e6 -> 1.33e6 particle-steps/s)
  export OMPI_MCA_mpi_yield_when_idle="${OMPI_MCA_mpi_yield_when_idle:-1}"
  cmd=("${mpi[@]}" "${cmd[@]}")
fi

if ! (cd "$work" && "${cmd[@]}") > "$work/out.txt" 2>&1; then
  cat "$work/out.txt" >&2
  echo "run_bench.sh: LIGGGHTS run failed" >&2
  exit 1
fi
[ "${RUN_BENCH_VERBOSE:-0}" = 1 ] && cat "$work/out.txt" >&2

# "Loop time of T on P procs for N steps with A atoms": the first line is the warm-up run, the
# last REPS lines are the timed runs
lines="$(grep '^Loop time of' "$work/out.txt" | tail -n "$reps" || true)"
nlines="$(printf '%s\n' "$lines" | grep -c '^Loop time of' || true)"
[ "$nlines" = "$reps" ] || { cat "$work/out.txt" >&2; echo "run_bench.sh: expected $reps timed 'Loop time' lines" >&2; exit 1; }
awk -v want="$steps" '
  { t = $4; n = $9; a = $12;
    if (n != want) { print "run_bench.sh: timed run has " n " steps, expected " want > "/dev/stderr"; bad = 1; exit 1 }
    if (best == "" || t < best) best = t }
  END { if (bad) exit 1
        if (best <= 0) { print "run_bench.sh: zero loop time" > "/dev/stderr"; exit 1 }
        printf "particle_steps_per_s=%.6g\n", a * want / best }' <<< "$lines"
