#!/usr/bin/env python3
"""The paper's fracture-area study (Fig. "fracture area against inlet pressure").

For each cohesion Ch, one preparation (compaction, cementation, fixing the walls) is run up
to the stage before injection; every inlet pressure then restarts from that checkpoint.
Writes <out>/fracture_sweep.csv, <out>/fracture_sweep.json and (with gnuplot)
<out>/fracture_area.png: fracture area against p_i, one curve per Ch, labelled with the
UCS from the UCS sweep's power law UCS = k (Ch Phi_c)^n (--ucs-k in MPa form, --ucs-n).

  scripts/heleshaw_sweep.py cases/heleshaw_small.yaml --cohesions 1e5 3e5 5e5 \
      --pressures 1e3 3e3 6e3 1e4 --out runs/heleshaw_sweep

Needs python3 and the built softsand (build/apps/softsand, or --exe).

Exit codes: 0 when every preparation and injection completed; 1 when any failed (they are
named at the end, the table keeps the others); 2 for bad arguments (usage). Values are
written exactly (shortest repr that reads back to the same number) in folder names and in
--set, so distinct values never share a folder.
"""
import argparse
import csv
import json
import math
import os
import subprocess
import sys
import time


def num(v):
    """The shortest text that reads back to exactly v (100000.0 -> '100000', 123456.7 ->
    '123456.7'); %g would round 123456.7 to 123457 and let close values share a folder."""
    if v == int(v) and abs(v) < 1e16:
        return str(int(v))
    return repr(float(v))


def finite_float(text):
    """argparse type: a finite number (nan and inf would name folders 'nan' and fail later)."""
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"'{text}' is not a number")
    if not math.isfinite(v):
        raise argparse.ArgumentTypeError(f"'{text}' is not a finite number")
    return v


def positive_int(text):
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"'{text}' is not an integer")
    if v < 1:
        raise argparse.ArgumentTypeError(f"'{text}' must be at least 1")
    return v


def check_arguments(ap, a):
    """Usage errors (exit 2 with a message) for what would otherwise fail with a traceback."""
    for name, values in (("--cohesions", a.cohesions), ("--pressures", a.pressures)):
        if len({num(v) for v in values}) != len(values):
            ap.error(f"{name} lists a value twice: {' '.join(num(v) for v in values)}")
    if any(v < 0 for v in a.cohesions):
        ap.error("--cohesions must be >= 0 Pa")
    if os.path.exists(a.out) and not os.path.isdir(a.out):
        ap.error(f"--out {a.out} exists and is not a folder")
    for d in a.merge:
        if not os.path.isfile(os.path.join(d, "fracture_sweep.json")):
            ap.error(f"--merge {d}: no fracture_sweep.json there")
    for d in a.collect:
        if not os.path.isdir(d):
            ap.error(f"--collect {d}: not a folder")
    running = not a.merge and not a.collect
    if running and not os.path.isfile(a.case):
        ap.error(f"case file {a.case} does not exist")
    if running and not (os.path.isfile(a.exe) and os.access(a.exe, os.X_OK)):
        ap.error(f"--exe {a.exe} is not an executable file (build softsand first, or give --exe)")


def run(cmd, log):
    with open(log, "w") as f:
        rc = subprocess.call(cmd, stdout=f, stderr=subprocess.STDOUT)
    return rc


KEYS = ["Ch_pa", "ucs_fit_pa", "sigma_pa", "phi", "z_c", "Phi_c", "inlet_pressure_pa", "fracture_area_cells",
        "fracture_area_m2", "fracture_new_open_cells", "open_clusters_after", "largest_open_cluster_cells",
        "inflow_rate_m3s", "outflow_over_inflow", "max_fluid_speed_m_s", "status", "wall_time_s"]


def write_table(out, rows, case=None, wall=None):
    """The table so far (rewritten after every run: an interrupted sweep keeps what finished)."""
    with open(os.path.join(out, "fracture_sweep.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=KEYS, extrasaction="ignore")
        w.writeheader()
        for r in rows:
            w.writerow(r)
    with open(os.path.join(out, "fracture_sweep.json"), "w") as f:
        json.dump({"case": case, "rows": rows, "wall_time_s": wall}, f, indent=1)


def prep_figures(prep, ch, a):
    m = json.load(open(os.path.join(prep, "summary.json")))["stages"][-1]["measurements"]
    ucs = 1e6 * a.ucs_k * (ch * m["Phi_c"] / 1e6) ** a.ucs_n if a.ucs_k is not None and m.get("Phi_c") else None
    return m["sigma_pa"], m.get("phi"), m["z_c"], m.get("Phi_c"), ucs


def collect(d, a):
    """Rows of the finished injections in sweep folder d."""
    rows = []
    for name in sorted(os.listdir(d)):
        if not name.startswith("inject_Ch") or not os.path.exists(os.path.join(d, name, "summary.json")):
            continue
        ch_s, p_s = name[len("inject_Ch"):].split("_p")
        ch, p = float(ch_s), float(p_s)
        s = json.load(open(os.path.join(d, name, "summary.json")))
        if s["status"] != "completed":
            continue
        sigma, phi, zc, Phic, ucs = prep_figures(os.path.join(d, f"prep_Ch{ch_s}"), ch, a)
        st = s["stages"][-1]
        rows.append({"Ch_pa": ch, "ucs_fit_pa": ucs, "sigma_pa": sigma, "phi": phi, "z_c": zc, "Phi_c": Phic,
                     "inlet_pressure_pa": p, "status": s["status"], "wall_time_s": st.get("wall_time_s"),
                     **{k: st.get(k) for k in KEYS if k in st}})
    return rows


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("case")
    ap.add_argument("--cohesions", type=finite_float, nargs="+", default=[], help="Ch values, Pa")
    ap.add_argument("--pressures", type=finite_float, nargs="+", default=[], help="inlet pressures, Pa")
    ap.add_argument("--merge", nargs="+", default=[], help="combine the tables of earlier sweep folders (run "
                    "in parallel, e.g. one per Ch) into --out instead of running")
    ap.add_argument("--out", required=True)
    ap.add_argument("--collect", nargs="+", default=[], help="rebuild the table from the run folders of earlier "
                    "sweeps (prep_Ch*/, inject_Ch*_p*/), e.g. of an interrupted one, into --out")
    ap.add_argument("--exe", default="build/apps/softsand")
    ap.add_argument("--threads", type=positive_int, default=2)
    ap.add_argument("--cohesion-key", default="stages.1.cohesion")
    ap.add_argument("--pressure-key", default="stages.3.pressures.0.value")
    ap.add_argument("--prepared-stage", default="fix", help="last stage of the preparation")
    ap.add_argument("--set", action="append", default=[], help="extra --set for every run")
    ap.add_argument("--ucs-k", type=finite_float, default=None, help="UCS[MPa] = k (Ch Phi_c [MPa])^n: k")
    ap.add_argument("--ucs-n", type=finite_float, default=3.0, help="... and n")
    a = ap.parse_args()
    check_arguments(ap, a)

    if a.collect:
        a.merge = a.merge or []
    if not a.merge and not a.collect and (not a.cohesions or not a.pressures):
        ap.error("give --cohesions and --pressures (or --merge / --collect)")
    if os.path.exists(a.out) and os.listdir(a.out):
        ap.error(f"{a.out} exists and is not empty; choose another --out (earlier results are kept)")
    os.makedirs(a.out)
    extra = []
    for s in a.set:
        extra += ["--set", s]
    rows = []
    failed = []  # what did not complete, named at the end
    t_start = time.time()
    for d in a.merge:
        rows += json.load(open(os.path.join(d, "fracture_sweep.json")))["rows"]
    if a.merge and a.ucs_k is not None:  # a newer UCS fit: relabel the merged rows
        for r in rows:
            r["ucs_fit_pa"] = 1e6 * a.ucs_k * (r["Ch_pa"] * r["Phi_c"] / 1e6) ** a.ucs_n if r.get("Phi_c") else None
    for d in a.collect:
        rows += collect(d, a)
    rows.sort(key=lambda r: (r["Ch_pa"], r["inlet_pressure_pa"]))
    if a.merge or a.collect:
        a.cohesions = sorted({r["Ch_pa"] for r in rows})
    for ch in ([] if (a.merge or a.collect) else a.cohesions):
        prep = os.path.join(a.out, f"prep_Ch{num(ch)}")
        cmd = [a.exe, "run", a.case, "--until-stage", a.prepared_stage, "--threads", str(a.threads), "--out", prep,
               "--set", f"{a.cohesion_key}={num(ch)}Pa"] + extra
        t0 = time.time()
        rc = run(cmd, prep + ".log")
        if rc != 0:
            print(f"preparation at Ch = {num(ch)} Pa failed (exit {rc}): see {prep}.log", file=sys.stderr)
            failed.append(f"{prep}: preparation exit {rc}; its {len(a.pressures)} injections skipped")
            continue
        prep_s = time.time() - t0
        ps = json.load(open(os.path.join(prep, "summary.json")))
        m = ps["stages"][-1]["measurements"]
        sigma, phi, zc, Phic = m["sigma_pa"], m.get("phi"), m["z_c"], m.get("Phi_c")
        ucs = None
        if a.ucs_k is not None and Phic:
            ucs = 1e6 * a.ucs_k * (ch * Phic / 1e6) ** a.ucs_n
        print(f"Ch = {ch:g} Pa: Sigma = {sigma:.4g} Pa, phi = {phi:.3f}, z_c = {zc:.2f}, Phi_c = {Phic:.3f}"
              + (f", UCS (fit) = {ucs:.4g} Pa" if ucs is not None else "") + f" ({prep_s:.0f} s)", flush=True)
        ck = os.path.join(prep, f"checkpoint_{a.prepared_stage}.h5")
        for p in a.pressures:
            d = os.path.join(a.out, f"inject_Ch{num(ch)}_p{num(p)}")
            cmd = [a.exe, "run", a.case, "--restart", ck, "--threads", str(a.threads), "--out", d,
                   "--set", f"{a.cohesion_key}={num(ch)}Pa", "--set", f"{a.pressure_key}={num(p)}Pa"] + extra
            t0 = time.time()
            rc = run(cmd, d + ".log")
            wall = time.time() - t0
            row = {"Ch_pa": ch, "ucs_fit_pa": ucs, "sigma_pa": sigma, "phi": phi, "z_c": zc, "Phi_c": Phic,
                   "inlet_pressure_pa": p, "status": "failed", "wall_time_s": wall}
            if rc == 0:
                s = json.load(open(os.path.join(d, "summary.json")))
                st = s["stages"][-1]
                row.update({"status": s["status"], "fracture_area_cells": st.get("fracture_area_cells"),
                            "fracture_area_m2": st.get("fracture_area_m2"),
                            "fracture_new_open_cells": st.get("fracture_new_open_cells"),
                            "open_clusters_after": st.get("open_clusters_after"),
                            "largest_open_cluster_cells": st.get("largest_open_cluster_cells"),
                            "inflow_rate_m3s": st.get("inflow_rate_m3s"),
                            "outflow_over_inflow": st.get("outflow_over_inflow"),
                            "max_fluid_speed_m_s": st.get("max_fluid_speed_m_s")})
            else:
                row["status"] = f"exit {rc} (see {d}.log)"
                failed.append(f"{d}: exit {rc}")
            rows.append(row)
            write_table(a.out, rows)
            print(f"  p_i = {p:g} Pa: {row['status']}, fracture area {row.get('fracture_area_cells')} cells, "
                  f"{wall:.0f} s", flush=True)
    write_table(a.out, rows, a.case, time.time() - t_start)

    # Plot: one curve per Ch (gnuplot, as the rest of softsand's figures).
    plot = ["set terminal pngcairo size 900,650", f"set output '{os.path.join(a.out, 'fracture_area.png')}'",
            "set xlabel 'inlet pressure p_i (kPa)'", "set ylabel 'fracture area (grid cells of the slice)'",
            "set title 'Fracture area against inlet pressure (" + os.path.basename(a.case) + ")' noenhanced",
            "set key left top", "set grid"]
    series = []
    for ch in a.cohesions:
        pts = sorted((r for r in rows if r["Ch_pa"] == ch and r.get("fracture_area_cells") is not None),
                     key=lambda r: r["inlet_pressure_pa"])
        if not pts:
            continue
        ucs = pts[0]["ucs_fit_pa"]
        label = f"Ch = {ch / 1e3:g} kPa, Sigma = {pts[0]['sigma_pa'] / 1e3:.3g} kPa" + \
            (f", UCS = {ucs / 1e3:.3g} kPa" if ucs is not None else "")
        series.append((label, [(r["inlet_pressure_pa"] / 1e3, r["fracture_area_cells"]) for r in pts]))
    if series:
        plot.append("plot " + ", ".join(f"'-' using 1:2 with linespoints lw 2 title '{l}'" for l, _ in series))
        for _, pts in series:
            plot += [f"{x} {y}" for x, y in pts] + ["e"]
        try:
            subprocess.run(["gnuplot"], input="\n".join(plot) + "\n", text=True, check=True)
        except (OSError, subprocess.CalledProcessError) as e:
            print(f"no PNG: gnuplot failed ({e}); the table is in fracture_sweep.csv", file=sys.stderr)
    print(f"sweep done in {time.time() - t_start:.0f} s: {a.out}/fracture_sweep.csv")
    if failed:
        print(f"heleshaw_sweep: {len(failed)} failed:\n  " + "\n  ".join(failed), file=sys.stderr)
        sys.exit(1)


if __name__ == "__main__":
    main()
