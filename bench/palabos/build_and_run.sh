#!/usr/bin/env bash
# Builds the Palabos peer (palabos_peer.cpp) against Debian's Palabos 1.5 (libplb-dev) and times
# it on a fully periodic N^3 D3Q19 box.
#
# Usage: bench/palabos/build_and_run.sh [--n N] [--warm W] [--iters I] [--reps R] [--ranks 1|2] [--trt]
#   defaults: N = 128, W = 5 warm-up iterations, I = 30 timed iterations, R = 1, 1 rank, BGK only.
#   --reps R times the I iterations R times back to back and keeps the fastest (shared machine).
#   A bare number is taken as N (so `build_and_run.sh 64` works as `--n 64`).
#   --ranks 2 also runs on 2 MPI ranks; --trt also times Palabos' TRTdynamics.
# Prints on stdout, one per line:
#   palabos_mlups_1t=<value>          (always; BGK, 1 rank)
#   palabos_trt_mlups_1t=<value>      (with --trt)
#   palabos_mlups_2t=<value>          (with --ranks 2)
#   palabos_trt_mlups_2t=<value>      (with --ranks 2 --trt)
# Exit codes: 0 ok; 3 Palabos (or mpicxx/mpirun) not installed; 2 usage; 1 build or run failed.
# The build goes to $PALABOS_PEER_BUILD_DIR (default ${TMPDIR:-/tmp}/softsand-palabos-peer) and is
# reused while palabos_peer.cpp is unchanged. The softsand build never needs any of this.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
n=128; warm=5; iters=30; reps=1; ranks=1; trt=0
while [ $# -gt 0 ]; do
  case "$1" in
    --n) n="$2"; shift 2;;
    --warm) warm="$2"; shift 2;;
    --iters) iters="$2"; shift 2;;
    --reps) reps="$2"; shift 2;;
    --ranks) ranks="$2"; shift 2;;
    --trt) trt=1; shift;;
    -h|--help) sed -n '2,19p' "$0"; exit 0;;
    [0-9]*) n="$1"; shift;;
    *) echo "build_and_run.sh: unknown argument '$1'" >&2; exit 2;;
  esac
done
case "$ranks" in 1|2) ;; *) echo "build_and_run.sh: --ranks must be 1 or 2" >&2; exit 2;; esac
for v in "$n" "$warm" "$iters" "$reps"; do
  case "$v" in ''|*[!0-9]*) echo "build_and_run.sh: N, W, I and R must be integers" >&2; exit 2;; esac
done

inc=/usr/include/palabos
lib=""
for d in /usr/lib/x86_64-linux-gnu /usr/lib64 /usr/lib /usr/local/lib; do
  [ -e "$d/libplb.so" ] && { lib="$d/libplb.so"; break; }
done
if [ ! -r "$inc/palabos3D.h" ] || [ -z "$lib" ]; then
  echo "build_and_run.sh: Palabos not found (Debian: apt-get install -y libplb-dev); no Palabos figures" >&2
  exit 3
fi
for tool in mpicxx mpirun pkg-config; do
  command -v "$tool" >/dev/null || { echo "build_and_run.sh: $tool not found (Palabos peer needs OpenMPI)" >&2; exit 3; }
done
pkg-config --exists eigen3 || { echo "build_and_run.sh: eigen3 (pkg-config) not found" >&2; exit 3; }

build="${PALABOS_PEER_BUILD_DIR:-${TMPDIR:-/tmp}/softsand-palabos-peer}"
mkdir -p "$build"
exe="$build/palabos_peer"
src="$here/palabos_peer.cpp"
if [ ! -x "$exe" ] || [ "$src" -nt "$exe" ]; then
  # shellcheck disable=SC2046
  if ! mpicxx -O3 -DNDEBUG -DPLB_MPI_PARALLEL $(pkg-config --cflags eigen3) -I"$inc" \
        "$src" -o "$exe.tmp" -lplb > "$build/build.log" 2>&1; then
    cat "$build/build.log" >&2
    echo "build_and_run.sh: building the Palabos peer failed" >&2
    exit 1
  fi
  mv "$exe.tmp" "$exe"
fi

mpirun_cmd=(mpirun)
[ "$(id -u)" = 0 ] && mpirun_cmd+=(--allow-run-as-root)
mpirun_cmd+=(--oversubscribe --bind-to none)
export OMPI_MCA_btl_vader_single_copy_mechanism=none   # containers without CMA/ptrace
# a waiting rank yields its core instead of spinning: on a shared, busy machine a spinning
# rank starves its partner (measured: 2-rank LIGGGHTS 0.56e6 -> 1.33e6 particle-steps/s)
export OMPI_MCA_mpi_yield_when_idle="${OMPI_MCA_mpi_yield_when_idle:-1}"

run_one() {  # run_one NRANKS OP -> prints the mlups value
  local np="$1" op="$2" out
  if [ "$np" = 1 ]; then
    out="$("$exe" "$n" "$warm" "$iters" "$op" 0.6 "$reps" 2>&1)" || { echo "$out" >&2; return 1; }
  else
    out="$("${mpirun_cmd[@]}" -np "$np" "$exe" "$n" "$warm" "$iters" "$op" 0.6 "$reps" 2>&1)" || { echo "$out" >&2; return 1; }
  fi
  [ "${PALABOS_PEER_VERBOSE:-0}" = 1 ] && echo "$out" >&2
  local v
  v="$(printf '%s\n' "$out" | sed -n 's/^mlups=//p' | tail -n 1)"
  [ -n "$v" ] || { echo "$out" >&2; echo "build_and_run.sh: no mlups line" >&2; return 1; }
  echo "$v"
}

ops=(bgk); [ "$trt" = 1 ] && ops+=(trt)
for np in $(seq 1 "$ranks"); do
  for op in "${ops[@]}"; do
    v="$(run_one "$np" "$op")" || exit 1
    if [ "$op" = bgk ]; then echo "palabos_mlups_${np}t=$v"; else echo "palabos_trt_mlups_${np}t=$v"; fi
  done
done
