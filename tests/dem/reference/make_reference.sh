#!/usr/bin/env bash
# Regenerate liggghts_reference.csv from the LIGGGHTS inputs in liggghts/.
# Needs the Debian package `liggghts` (LIGGGHTS-PUBLIC 3.8.0) and python3 (standard library only).
# Usage: tests/dem/reference/make_reference.sh [OUTPUT_CSV]   (default: liggghts_reference.csv beside this script)
# Takes about 15 s of CPU on one core. Every run is serial (1 MPI rank, no mpirun needed).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
csv="${1:-$here/liggghts_reference.csv}"
lig="${LIGGGHTS:-liggghts}"
command -v "$lig" >/dev/null || { echo "make_reference.sh: '$lig' not found (apt-get install -y liggghts)" >&2; exit 3; }
py="$(command -v python3)"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

run() {  # run INPUT TXT [-var k v ...]
  local input="$1" txt="$2"; shift 2
  (cd "$work" && "$lig" -in "$here/liggghts/$input" -log none -echo none -screen none -var out "$txt" "$@") \
    || { echo "LIGGGHTS failed on $input $*" >&2; exit 1; }
}

tmp="$work/rows.csv"
echo "scene,quantity,value,unit" > "$tmp"

for e in 0.055 0.5 0.9 1.0; do
  run pp_normal.in pp_$e.txt -var e $e
  "$py" "$here/extract.py" pp_normal "pp_normal_e$e" "$work/pp_$e.txt" analytic=$([ $e = 1.0 ] && echo 1 || echo 0) >> "$tmp"
done
# the same collision at a 10x larger step (2,000 steps per contact), for cheaper tests
run pp_normal.in pp_dt1e-7.txt -var e 0.5 -var dt 1e-7 -var nsteps 4500
"$py" "$here/extract.py" pp_normal "pp_normal_e0.5_dt1e-7" "$work/pp_dt1e-7.txt" >> "$tmp"

for e in 0.055 0.5 0.9 1.0; do
  run pw_normal.in pw_$e.txt -var e $e
  "$py" "$here/extract.py" pw_normal "pw_normal_e$e" "$work/pw_$e.txt" analytic=$([ $e = 1.0 ] && echo 1 || echo 0) >> "$tmp"
done

# inside of a cylinder wall (radius 5 mm): LIGGGHTS treats it like a plane (R* = R)
run pw_cylinder.in pc_0.5.txt -var e 0.5
"$py" "$here/extract.py" pw_normal "pcyl_inside_normal_e0.5" "$work/pc_0.5.txt" >> "$tmp"

for a in 10 30 45 60 80; do
  run pw_oblique.in obl_$a.txt -var angle $a
  "$py" "$here/extract.py" pw_oblique "pw_oblique_${a}deg" "$work/obl_$a.txt" angle=$a >> "$tmp"
done

run cohesive_pair.in coh.txt -var ch 3e5
"$py" "$here/extract.py" cohesive_pair cohesive_pair_Ch3e5 "$work/coh.txt" ch=3e5 >> "$tmp"

run pw_cohesive.in pwc.txt -var ch 3e5
"$py" "$here/extract.py" pw_cohesive pw_cohesive_Ch3e5 "$work/pwc.txt" ch=3e5 >> "$tmp"

run coulomb_with_cohesion.in cc_off.txt -var reduce off
"$py" "$here/extract.py" coulomb coulomb_with_cohesion "$work/cc_off.txt" >> "$tmp"
run coulomb_with_cohesion.in cc_on.txt -var reduce on
"$py" "$here/extract.py" coulomb coulomb_with_cohesion_tangential_reduce_on "$work/cc_on.txt" >> "$tmp"

run packing_periodic.in pk.txt -var data "$here/liggghts/packing_500.data"
"$py" "$here/extract.py" packing packing_periodic_500 "$work/pk.txt" >> "$tmp"

mv "$tmp" "$csv"
echo "wrote $csv ($(($(wc -l < "$csv") - 1)) rows)"
