#!/usr/bin/env python3
"""Turn the per-step text written by the LIGGGHTS scenes (fix print) into CSV rows.

Usage: extract.py KIND SCENE FILE [key=value ...]
Prints rows "scene,quantity,value,unit" (no header) on stdout.
KIND is one of pp_normal, pw_normal, pw_oblique, cohesive_pair, pw_cohesive, coulomb, packing.
Only the Python standard library is used.
"""
import math
import sys

R = 0.68e-3          # sphere radius [m]
RHO = 2650.0         # density [kg/m^3]
YOUNG = 1e7          # [Pa]
NU = 0.15
MASS = 4.0 / 3.0 * math.pi * R ** 3 * RHO
YSTAR = YOUNG / (2.0 * (1.0 - NU * NU))      # LIGGGHTS Yeff for one material
GSTAR = YOUNG / (4.0 * (2.0 - NU) * (1.0 + NU))


def load(path):
    rows = []
    with open(path) as f:
        for line in f:
            s = line.split()
            if not s or not s[0][0] in "0123456789-.+":
                continue
            rows.append([float(v) for v in s])
    return rows


def fmt(v):
    if isinstance(v, int):
        return str(v)
    return repr(float(v))


def out(scene, q, v, unit):
    print(f"{scene},{q},{fmt(v)},{unit}")


def contact_window(ts, deltas, t0, delta0):
    """Contact start/end by linear interpolation of the overlap's zero crossings.

    ts/deltas: sampled every step, starting at step 1; (t0, delta0) is the state
    at step 0. Returns (t_start, t_end, steps_in_contact, max_overlap)."""
    t_prev, d_prev = t0, delta0
    t_start = t_end = None
    nsteps = 0
    dmax = -1.0
    for t, d in zip(ts, deltas):
        if t_start is None:
            if d > 0.0:
                t_start = t_prev + (t - t_prev) * (0.0 - d_prev) / (d - d_prev)
        if t_start is not None and t_end is None:
            if d > 0.0:
                nsteps += 1
                dmax = max(dmax, d)
            else:
                t_end = t_prev + (t - t_prev) * (0.0 - d_prev) / (d - d_prev)
                break
        t_prev, d_prev = t, d
    if t_start is None or t_end is None:
        raise SystemExit("contact did not start and end within the run")
    return t_start, t_end, nsteps, dmax


def hertz_undamped(rs, ms, v):
    """Analytic Hertz impact (no damping): max overlap and contact duration."""
    dmax = (15.0 * ms * v * v / (16.0 * YSTAR * math.sqrt(rs))) ** 0.4
    # t_c = 2 (dmax/v) * int_0^1 (1 - x^(5/2))^(-1/2) dx = 2 (dmax/v) * (2/5) B(2/5, 1/2)
    integral = 0.4 * math.gamma(0.4) * math.gamma(0.5) / math.gamma(0.9)
    return dmax, 2.0 * integral * dmax / v


def pp_normal(scene, rows, p):
    # columns: t x1 x2 vx1 vx2 ; initial: x = -/+0.6801 mm, v = +/-0.1 m/s
    ts = [r[0] for r in rows]
    deltas = [2.0 * R - (r[2] - r[1]) for r in rows]
    t_s, t_e, n, dmax = contact_window(ts, deltas, 0.0, 2.0 * R - 2 * 0.00068010)
    v_rel_in = 0.2
    last = rows[-1]
    if not (2.0 * R - (last[2] - last[1]) < 0.0):
        raise SystemExit("spheres still in contact at the end of the run")
    v_rel_out = last[4] - last[3]
    out(scene, "restitution", v_rel_out / v_rel_in, "1")
    out(scene, "contact_time", t_e - t_s, "s")
    out(scene, "max_overlap", dmax, "m")
    out(scene, "contact_steps", n, "steps")
    out(scene, "vx1_after", last[3], "m/s")
    out(scene, "vx2_after", last[4], "m/s")
    if p.get("analytic") == "1":
        dm, tc = hertz_undamped(R / 2.0, MASS / 2.0, v_rel_in)
        out(scene, "analytic_max_overlap", dm, "m")
        out(scene, "analytic_contact_time", tc, "s")


def pw_normal(scene, rows, p):
    # columns: t z vz ; initial z = 0.6801 mm, vz = -0.1 m/s
    ts = [r[0] for r in rows]
    deltas = [R - r[1] for r in rows]
    t_s, t_e, n, dmax = contact_window(ts, deltas, 0.0, R - 0.00068010)
    last = rows[-1]
    if not (R - last[1] < 0.0):
        raise SystemExit("sphere still in contact at the end of the run")
    out(scene, "restitution", last[2] / 0.1, "1")
    out(scene, "contact_time", t_e - t_s, "s")
    out(scene, "max_overlap", dmax, "m")
    out(scene, "contact_steps", n, "steps")
    out(scene, "vz_after", last[2], "m/s")
    if p.get("analytic") == "1":
        dm, tc = hertz_undamped(R, MASS, 0.1)
        out(scene, "analytic_max_overlap", dm, "m")
        out(scene, "analytic_contact_time", tc, "s")


def pw_oblique(scene, rows, p):
    # columns: t x z vx vz omegay
    ang = float(p["angle"])
    vx0 = 0.1 * math.sin(math.radians(ang))
    vz0 = -0.1 * math.cos(math.radians(ang))
    ts = [r[0] for r in rows]
    deltas = [R - r[2] for r in rows]
    t_s, t_e, n, dmax = contact_window(ts, deltas, 0.0, R - 0.00068010)
    last = rows[-1]
    if not (R - last[2] < 0.0):
        raise SystemExit("sphere still in contact at the end of the run")
    vx, vz, wy = last[3], last[4], last[5]
    out(scene, "vt_before", vx0, "m/s")
    out(scene, "vn_before", vz0, "m/s")
    out(scene, "vt_after", vx, "m/s")
    out(scene, "vn_after", vz, "m/s")
    out(scene, "omega_y_after", wy, "rad/s")
    out(scene, "contact_point_vt_after", vx - R * wy, "m/s")
    out(scene, "restitution_normal", -vz / vz0, "1")
    out(scene, "rebound_angle", math.degrees(math.atan2(vx, vz)), "deg")
    out(scene, "contact_time", t_e - t_s, "s")
    out(scene, "max_overlap", dmax, "m")


def sjkr_area(d):
    return -math.pi / 4.0 * ((d - 2 * R) * d * d * (d + 2 * R)) / (d * d)


def cohesive_pair(scene, rows, p):
    # columns: t x1 x2 vx1 vx2 fx1 (every 100 steps)
    ch = float(p.get("ch", 3e5))
    last = rows[-1]
    d = last[2] - last[1]
    delta = 2.0 * R - d
    out(scene, "equilibrium_overlap", delta, "m")
    out(scene, "net_normal_force", last[5], "N")
    out(scene, "relative_velocity_end", last[4] - last[3], "m/s")
    rs = R / 2.0
    out(scene, "hertz_force_at_equilibrium", 4.0 / 3.0 * YSTAR * math.sqrt(rs * delta) * delta, "N")
    out(scene, "sjkr_force_at_equilibrium", ch * sjkr_area(d), "N")
    # analytic: Hertz(delta) = Ch*A(delta), solved by bisection
    lo, hi = 1e-12, 1e-4
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        g = 4.0 / 3.0 * YSTAR * math.sqrt(rs * mid) * mid - ch * sjkr_area(2 * R - mid)
        if g < 0.0:
            lo = mid
        else:
            hi = mid
    out(scene, "analytic_equilibrium_overlap", 0.5 * (lo + hi), "m")


def pw_cohesive(scene, rows, p):
    # columns: t z vz fz (every 100 steps)
    ch = float(p.get("ch", 3e5))
    last = rows[-1]
    delta = R - last[1]
    area = math.pi * (R * R - last[1] * last[1])
    out(scene, "equilibrium_overlap", delta, "m")
    out(scene, "net_normal_force", last[3], "N")
    out(scene, "velocity_end", last[2], "m/s")
    out(scene, "hertz_force_at_equilibrium", 4.0 / 3.0 * YSTAR * math.sqrt(R * delta) * delta, "N")
    out(scene, "sjkr_force_at_equilibrium", ch * area, "N")
    lo, hi = 1e-12, 1e-4
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        g = 4.0 / 3.0 * YSTAR * math.sqrt(R * mid) * mid - ch * math.pi * (2.0 * R * mid - mid * mid)
        if g < 0.0:
            lo = mid
        else:
            hi = mid
    out(scene, "analytic_equilibrium_overlap", 0.5 * (lo + hi), "m")


def coulomb(scene, rows, p):
    # columns: t x1 y1 x2 y2 fx1 fy1 fz1 ; stage 2 only; sphere 2 moves at vy = 0.01 m/s
    mu = 0.7
    e = 0.055
    ch = 3e5
    lne = math.log(e)
    beta = lne / math.sqrt(lne * lne + math.pi * math.pi)
    # sphere 1 is in a fix freeze group: LIGGGHTS (as LAMMPS) then takes the effective mass of
    # the pair as the other sphere's mass (the frozen one counts as infinitely heavy)
    rs, ms = R / 2.0, MASS
    last = rows[-1]
    t, x1, y1, x2, y2, fx, fy, fz = last
    dx, dy = x1 - x2, y1 - y2
    d = math.hypot(dx, dy)
    nx, ny = dx / d, dy / d                       # from sphere 2 to sphere 1
    fn = fx * nx + fy * ny                        # > 0: repulsive on sphere 1
    ftx, fty = fx - fn * nx, fy - fn * ny
    ft = math.sqrt(ftx * ftx + fty * fty + fz * fz)
    delta = 2.0 * R - d
    sq = math.sqrt(rs * delta)
    fh = 4.0 / 3.0 * YSTAR * sq * delta
    vn = (0.0 - 0.0) * nx + (0.0 - 0.01) * ny     # (v1 - v2) . n
    gamman = -2.0 * math.sqrt(5.0 / 6.0) * beta * math.sqrt(2.0 * YSTAR * sq * ms)
    frep = fh - gamman * vn                       # Hertz + damping: what the normal model returns
    fcoh = ch * sjkr_area(d)
    out(scene, "overlap", delta, "m")
    out(scene, "tangential_force", ft, "N")
    out(scene, "net_normal_force", fn, "N")
    out(scene, "hertz_plus_damping_force", frep, "N")
    out(scene, "sjkr_force", fcoh, "N")
    out(scene, "Ft_over_mu_Fhertz", ft / (mu * frep), "1")
    out(scene, "Ft_over_mu_absFnet", ft / (mu * abs(fn)), "1")


def packing(scene, rows, p):
    # columns: step ke_trans ke_rot contacts x1 y1 z1 vx1 omegax1 fx1 (every step from step 1)
    names = ["ke_trans", "ke_rot", "contacts", "x_atom1", "y_atom1", "z_atom1", "vx_atom1",
             "omegax_atom1", "fx_atom1"]
    units = ["J", "J", "1", "m", "m", "m", "m/s", "rad/s", "N"]
    bystep = {int(r[0]): r for r in rows}
    for st in (1, 10, 100, 1000, 2000):
        r = bystep[st]
        for k, (nm, u) in enumerate(zip(names, units)):
            v = r[k + 1]
            out(scene, f"{nm}_step{st}", int(v) if nm == "contacts" else v, u)


KINDS = {"pp_normal": pp_normal, "pw_normal": pw_normal, "pw_oblique": pw_oblique,
         "cohesive_pair": cohesive_pair, "pw_cohesive": pw_cohesive, "coulomb": coulomb,
         "packing": packing}

if __name__ == "__main__":
    kind, scene, path = sys.argv[1:4]
    params = dict(a.split("=", 1) for a in sys.argv[4:])
    KINDS[kind](scene, load(path), params)
