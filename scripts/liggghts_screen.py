#!/usr/bin/env python3
"""The LIGGGHTS peer on a sift case's own screen (docs/performance.md, "The peer on the real screen").

Builds, from a sift case TOML, the same perforated, inclined, vibrating deck for Debian's LIGGGHTS 3.8
(`apt-get install liggghts`, or `SIFT_WITH_PEERS=1 scripts/setup.sh`), runs it, and reads its outflow
back as sift's % passing per size class. Python 3.11 standard library only.

  liggghts_screen.py build CASE.toml -o DIR [--end-time S] [--time-step-s DT] [--impact-speed-m-s V]
                     [--rolling epsd2|cdt] [--tangential-damping] [--checkpoint-every-s S] [--seed N]
  liggghts_screen.py run DIR [--np P] [--resume [--restart F]] [--end-time S]   LIGGGHTS in DIR (its cwd)
  liggghts_screen.py passing DIR [--t0 S] [--t1 S]                  % passing per class, JSON on stdout
  liggghts_screen.py compare LIGGGHTS.json SIFT_ATTEMPTS.json        the two side by side (Markdown)
  liggghts_screen.py rest CASE.toml -o DIR [--run]                  spheres resting on the static deck
  liggghts_screen.py loop-rate LOG [--run-index K]                  particle-steps/s of one LIGGGHTS run

What `build` writes into DIR (every path in the inputs is relative to DIR, so DIR can move):
  deck.stl     the perforated plate: top face with the holes, bottom face, the four walls of every hole,
               the two end faces; one conforming triangulation (no T-junctions: every edge is shared by
               exactly two triangles, except those on the periodic sides x = 0 and x = W, whose partners
               are LIGGGHTS's periodic images), so its mesh-edge bookkeeping sees a closed solid
  back.stl     the back wall at y = 0 above the plate (sift: the plane y = 0, solid behind it)
  under.stl    the outflow plane under the deck; end.stl  the outflow plane at the discharge end y = L
  in.common    the model: materials, meshes and their motion, feed, outflow, output (included by:)
  in.screen    from t = 0 to the end; in.resume on from a restart to the end; in.window nwin steps from a
               restart (the timing driver's window)
  screen.json  what the parser needs (time step, classes, window) and the sift -> LIGGGHTS mapping table

Frames: LIGGGHTS runs in sift's deck frame at rest (docs/physics.md): X across (periodic), Y along the
flow from the back wall (y = 0) to the discharge end (y = L), Z normal to the deck, top face at z = 0,
gravity tilted to (0, g sin(theta), -g cos(theta)). The deck with its back wall (and the two outflow
planes, whose positions sift also takes in the deck frame) moves rigidly by s(t) = A sin(2 pi f t) (0, cos b, sin b):
`fix move/mesh viblin` moves by C (cos(w t + phi) - cos(phi)) along its axis, so phi = -pi/2 gives
C sin(w t) with the deck at rest position and full speed A w at t = 0, as sift's DeckMotion.
"""
import argparse
import glob
import json
import math
import os
import re
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

G = 9.81  # m/s^2, core/units.hpp kGravity
Z95 = 1.959963984540054
FEED_INTERVAL_S = 0.005  # sift feeds a batch every 5 ms (dem/screen_simulation.hpp kFeedInterval)
PASSING_BLOCKS = 10  # stats/attempt_stats.hpp kPassingBlocks


# ----------------------------------------------------------------------------------------------------
# The case, read as sift reads it (core/case_schema.cpp: units and defaults of the optional keys)
# ----------------------------------------------------------------------------------------------------


def mm(v):
    return 1e-3 * float(v)


def load_case(path):
    with open(path, "rb") as f:
        t = tomllib.load(f)
    d, v, m, fd, r = t["deck"], t["vibration"], t["material"], t["feed"], t.get("run", {})
    dc = t.get("deck_contact", {})
    c = {
        "name": d.get("name", Path(path).stem),
        "ax": mm(d["aperture_x_mm"]), "ay": mm(d["aperture_y_mm"]),
        "bx": mm(d["bar_x_mm"]), "by": mm(d["bar_y_mm"]),
        "L": mm(d["length_mm"]), "W": mm(d["width_mm"]), "t": mm(d["thickness_mm"]),
        "incline": math.radians(float(d["incline_deg"])),
        "A": mm(v["amplitude_mm"]), "f": float(v["frequency_hz"]), "beta": math.radians(float(v["angle_deg"])),
        "rho": float(m["density_kg_m3"]), "E": float(m["young_pa"]), "nu": float(m["poisson"]),
        "mu_s": float(m["sliding_friction"]), "mu_r": float(m["rolling_friction"]), "gamma": float(m["damping_s"]),
        # [deck_contact]: the deck's own friction and damping with the particles' elastic constants
        "deck_mu_s": float(dc.get("sliding_friction", m["sliding_friction"])),
        "deck_mu_r": float(dc.get("rolling_friction", m["rolling_friction"])),
        "deck_gamma": float(dc.get("damping_s", m["damping_s"])),
        "rate": float(fd["rate_kg_s"]),
        "d": [mm(x) for x in fd["diameters_mm"]],
        "w": [float(x) for x in fd["mass_fractions"]],
        "zone_start": mm(fd.get("zone_start_mm", 0.0)), "zone_length": mm(fd.get("zone_length_mm", 50.0)),
        "drop": mm(fd.get("drop_height_mm", 20.0)), "inlet": float(fd.get("inlet_speed_m_s", 0.1)),
        "end_time": float(r["end_time_s"]), "steady_from": float(r.get("steady_from_s", 0.0)),
        "checkpoint_every": float(r.get("checkpoint_every_s", 0.5)),
        "impact_speed": float(r.get("max_impact_speed_m_s", 1.0)),
        "skin": mm(r.get("skin_mm", 0.5)), "seed": int(r.get("seed", 1)),
        "time_step": r.get("time_step_s"),
    }
    if len(c["d"]) != len(c["w"]):
        sys.exit("feed.diameters_mm and feed.mass_fractions differ in length")
    px = c["ax"] + c["bx"]
    n = round(c["W"] / px)
    if abs(c["W"] / px - n) > 1e-6 * c["W"] / px:  # as PerforatedDeck: the X wrap needs whole pitches
        sys.exit(f"deck.width_mm {c['W'] * 1e3} is not a whole number of pitches a_x + b_x = {px * 1e3} mm")
    return c


def automatic_time_step(c):
    """sift's automatic step (core/contact_time.cpp): min(t_c / 12.5, 0.2 T_R) of the smallest sphere, t_c the
    undamped Hertz contact time of two such spheres at run.max_impact_speed_m_s, T_R its Rayleigh time."""
    if c["time_step"] is not None:
        return float(c["time_step"])
    d = min(c["d"])
    r = 0.5 * d
    m = c["rho"] * math.pi / 6 * d**3
    ystar = c["E"] / (1 - c["nu"] ** 2)  # Y~ of docs/physics.md
    k = 2.0 / 3.0 * ystar * math.sqrt(0.5 * r)  # reduced radius r/2
    v = max(c["impact_speed"], 1e-3)
    xi_max = (5 * 0.5 * m * v * v / (4 * k)) ** 0.4  # reduced mass m/2
    t_c = 2.9432 * xi_max / v
    shear = c["E"] / (2 * (1 + c["nu"]))
    t_r = math.pi * r * math.sqrt(c["rho"] / shear) / (0.1631 * c["nu"] + 0.8766)
    return min(t_c / 12.5, 0.2 * t_r)


# ----------------------------------------------------------------------------------------------------
# Restitution of sift's damped Hertz law, so that LIGGGHTS (which takes a restitution) gets the same one
# ----------------------------------------------------------------------------------------------------


def sift_restitution(c, r_eff, m_eff, gamma, v):
    """Normal restitution of sift's law F = Y~ sqrt(R) sqrt(xi) [(2/3) xi + gamma dxi/dt], clipped at 0
    (dem/hertz_normal.hpp), for an impact at speed v with reduced radius r_eff and reduced mass m_eff.
    Integrated with RK4 at t_c / 4000; the contact ends when the force first returns to zero (the clip
    holds it there and the bodies separate at the speed they have then). `sift contact` gives the same
    number for equal spheres (--against sphere) and a sphere on the deck (--against wall)."""
    kk = c["E"] / (1 - c["nu"] ** 2) * math.sqrt(r_eff)

    def force(xi, xid):
        return kk * math.sqrt(max(xi, 0.0)) * (2.0 / 3.0 * xi + gamma * xid)

    xi_max = (5 * m_eff * v * v / (4 * (2.0 / 3.0) * kk)) ** 0.4
    h = 2.9432 * xi_max / v / 4000.0
    xi, xid, steps = 0.0, v, 0
    while True:
        def acc(a, b):
            return -force(a, b) / m_eff
        k1x, k1v = xid, acc(xi, xid)
        k2x, k2v = xid + 0.5 * h * k1v, acc(xi + 0.5 * h * k1x, xid + 0.5 * h * k1v)
        k3x, k3v = xid + 0.5 * h * k2v, acc(xi + 0.5 * h * k2x, xid + 0.5 * h * k2v)
        k4x, k4v = xid + h * k3v, acc(xi + h * k3x, xid + h * k3v)
        nxi = xi + h / 6 * (k1x + 2 * k2x + 2 * k3x + k4x)
        nxid = xid + h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v)
        steps += 1
        f_old, f_new = force(xi, xid), force(nxi, nxid)
        if steps > 2 and (f_new <= 0 or nxi <= 0):
            # linear interpolation of the rebound speed at the zero of the force (or of the overlap)
            s = f_old / (f_old - f_new) if f_old != f_new else 1.0
            s = min(max(s, 0.0), 1.0)
            return -(xid + s * (nxid - xid)) / v
        xi, xid = nxi, nxid
        if steps > 100000:
            raise RuntimeError("restitution integration did not end")


def sphere_mass(c, d):
    return c["rho"] * math.pi / 6 * d**3


def mapping(c, v_ref):
    """The per-type-pair constants: types 1..N the size classes, type N+1 the deck (all meshes)."""
    n = len(c["d"])
    e = [[0.5] * (n + 1) for _ in range(n + 1)]
    mu_s = [[c["mu_s"]] * (n + 1) for _ in range(n + 1)]
    mu_r = [[c["mu_r"]] * (n + 1) for _ in range(n + 1)]
    for i in range(n):
        ri, mi = 0.5 * c["d"][i], sphere_mass(c, c["d"][i])
        for j in range(n):
            rj, mj = 0.5 * c["d"][j], sphere_mass(c, c["d"][j])
            e[i][j] = sift_restitution(c, ri * rj / (ri + rj), mi * mj / (mi + mj), c["gamma"], v_ref)
            # sift's rolling moment on sphere i is mu_r R_i |F_n| (eq. 2); LIGGGHTS's epsd2 caps (cdt sets)
            # the torque at mu_r' R* |F_n| with R* = R_i R_j / (R_i + R_j), the same on both spheres. mu_r'
            # makes LIGGGHTS's torque the mean of sift's two, mu_r (R_i + R_j) / 2 |F_n| (2 mu_r for equal
            # spheres).
            mu_r[i][j] = c["mu_r"] * (ri + rj) ** 2 / (2 * ri * rj)
        # against the deck: R* = R_i, m* = m_i in both codes, so mu_r' = mu_r exactly
        e[i][n] = e[n][i] = sift_restitution(c, ri, mi, c["deck_gamma"], v_ref)
        mu_s[i][n] = mu_s[n][i] = c["deck_mu_s"]
        mu_r[i][n] = mu_r[n][i] = c["deck_mu_r"]
    # LIGGGHTS derives its damping from ln(e): keep e strictly inside (0, 1)
    e = [[min(max(x, 1e-4), 0.9999) for x in row] for row in e]
    return e, mu_s, mu_r


# ----------------------------------------------------------------------------------------------------
# The deck as an STL mesh
# ----------------------------------------------------------------------------------------------------


def deck_lattice(c):
    """Hole edges as sift's PerforatedDeck places them: hole (i, j) spans x in [b_x/2 + i p_x, + a_x],
    y in [b_y/2 + j p_y, + a_y]; every column across (the width is whole pitches), and the rows along Y
    that end strictly before L (a bar of positive width closes the plate)."""
    px, py = c["ax"] + c["bx"], c["ay"] + c["by"]
    nx = round(c["W"] / px)
    tol = 1e-9 * py
    ny = 0
    while 0.5 * c["by"] + ny * py + c["ay"] < c["L"] - tol:
        ny += 1
    hx = [(0.5 * c["bx"] + i * px, 0.5 * c["bx"] + i * px + c["ax"]) for i in range(nx)]
    hy = [(0.5 * c["by"] + j * py, 0.5 * c["by"] + j * py + c["ay"]) for j in range(ny)]
    return hx, hy


class Stl:
    def __init__(self, name):
        self.name, self.facets = name, []

    def tri(self, a, b, c):
        # normal from the winding (counter-clockwise seen from the side it points to)
        u = [b[k] - a[k] for k in range(3)]
        v = [c[k] - a[k] for k in range(3)]
        n = [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]]
        s = math.sqrt(sum(x * x for x in n)) or 1.0
        self.facets.append(([x / s for x in n], a, b, c))

    def quad(self, a, b, c, d):
        """Rectangle a-b-c-d, counter-clockwise seen from the side its normal points to."""
        self.tri(a, b, c)
        self.tri(a, c, d)

    def write(self, path):
        with open(path, "w") as f:
            f.write(f"solid {self.name}\n")
            for n, *vs in self.facets:
                f.write(f"  facet normal {n[0]:.9g} {n[1]:.9g} {n[2]:.9g}\n    outer loop\n")
                for v in vs:
                    f.write(f"      vertex {v[0]:.9g} {v[1]:.9g} {v[2]:.9g}\n")
                f.write("    endloop\n  endfacet\n")
            f.write(f"endsolid {self.name}\n")
        return len(self.facets)


def deck_stl(c):
    """The plate z in [-t, 0] over x in [0, W], y in [0, L] with its holes, as one closed surface.

    The faces are cut along every hole edge in x and y (a tensor grid), so that a top-face triangle and the
    wall below a rim share that rim edge whole: LIGGGHTS decides per edge whether a sphere may touch it as an
    edge (a convex rim) or not (an edge between two coplanar triangles), which needs each edge to belong to
    exactly two triangles. A triangulation with T-junctions would leave active edges lying inside a flat
    face, where a sphere could get a second (edge) contact on top of the face's."""
    hx, hy = deck_lattice(c)
    xs = [0.0] + [x for h in hx for x in h] + [c["W"]]
    ys = [0.0] + [y for h in hy for y in h] + [c["L"]]
    t = c["t"]
    s = Stl("deck")
    for ix in range(len(xs) - 1):
        for iy in range(len(ys) - 1):
            if ix % 2 == 1 and iy % 2 == 1:
                continue  # cell (2i+1, 2j+1) is hole (i, j)
            x0, x1, y0, y1 = xs[ix], xs[ix + 1], ys[iy], ys[iy + 1]
            s.quad((x0, y0, 0), (x1, y0, 0), (x1, y1, 0), (x0, y1, 0))  # top, normal +z
            s.quad((x0, y0, -t), (x0, y1, -t), (x1, y1, -t), (x1, y0, -t))  # bottom, normal -z
    for (xa, xb) in hx:
        for (ya, yb) in hy:
            # the four walls, normals into the hole
            s.quad((xa, ya, -t), (xa, yb, -t), (xa, yb, 0), (xa, ya, 0))  # x = xa, normal +x
            s.quad((xb, ya, -t), (xb, ya, 0), (xb, yb, 0), (xb, yb, -t))  # x = xb, normal -x
            s.quad((xa, ya, -t), (xa, ya, 0), (xb, ya, 0), (xb, ya, -t))  # y = ya, normal +y
            s.quad((xa, yb, -t), (xb, yb, -t), (xb, yb, 0), (xa, yb, 0))  # y = yb, normal -y
    for ix in range(len(xs) - 1):
        x0, x1 = xs[ix], xs[ix + 1]
        s.quad((x0, c["L"], -t), (x1, c["L"], -t), (x1, c["L"], 0), (x0, c["L"], 0))  # discharge end, +y
        s.quad((x0, 0, -t), (x0, 0, 0), (x1, 0, 0), (x1, 0, -t))  # feed end, -y (under the back wall)
    return s, len(hx), len(hy)


def plane_stl(name, corners):
    s = Stl(name)
    s.quad(*corners)
    return s


# ----------------------------------------------------------------------------------------------------
# The LIGGGHTS input
# ----------------------------------------------------------------------------------------------------


def next_prime(n):
    """LIGGGHTS's random streams want prime seeds above 10000."""
    def prime(k):
        if k < 2 or k % 2 == 0:
            return k == 2
        i = 3
        while i * i <= k:
            if k % i == 0:
                return False
            i += 2
        return True
    while not prime(n):
        n += 1
    return n


def matrix(name, rows):
    n = len(rows)
    lines = [f"fix             {name} peratomtypepair {n} &"]
    for k, row in enumerate(rows):
        lines.append("                " + " ".join(f"{x:.6g}" for x in row) + (" &" if k < n - 1 else ""))
    return "\n".join(lines)


def geometry(c):
    dmax, dmin = max(c["d"]), min(c["d"])
    g = {}
    g["z_under"] = -c["t"] - 0.5 * dmin  # sift's pass level -t - R for the finest class (see below)
    g["z_top"] = c["drop"] + 3 * dmax + 0.05  # the box, the back wall and the end plane reach this high
    g["z_lo"] = g["z_under"] - 2 * dmax - 0.005
    g["y_lo"] = -0.005
    g["y_hi"] = c["L"] + 2 * dmax + 0.02
    return g


def write_inputs(c, out, dt, args):
    n = len(c["d"])
    g = geometry(c)
    e, mu_s, mu_r = mapping(c, args.impact_speed_m_s)
    deck, nx, ny = deck_stl(c)
    ntri = deck.write(out / "deck.stl")
    W, L = c["W"], c["L"]
    plane_stl("back", [(0, 0, 0), (W, 0, 0), (W, 0, g["z_top"]), (0, 0, g["z_top"])]).write(out / "back.stl")
    plane_stl("under", [(0, g["y_lo"] + 0.001, g["z_under"]), (0, L + 0.01, g["z_under"]),
                        (W, L + 0.01, g["z_under"]), (W, g["y_lo"] + 0.001, g["z_under"])]).write(out / "under.stl")
    plane_stl("end", [(0, L, g["z_under"]), (W, L, g["z_under"]), (W, L, g["z_top"]),
                      (0, L, g["z_top"])]).write(out / "end.stl")

    end_time = args.end_time if args.end_time is not None else c["end_time"]
    nend = round(end_time / dt)
    insert_every = max(1, round(FEED_INTERVAL_S / dt))
    nthermo = max(1, round(0.01 / dt))
    nrestart = max(1, round(args.checkpoint_every_s / dt))
    seed0 = 15485863 + 7919 * (args.seed if args.seed is not None else c["seed"])
    seeds = []
    s = seed0
    for _ in range(n + 2):
        s = next_prime(s + 1)
        seeds.append(s)
    dmax = max(c["d"])
    gy, gz = math.sin(c["incline"]), -math.cos(c["incline"])
    axis = (0.0, math.cos(c["beta"]), math.sin(c["beta"]))
    roll = args.rolling
    tdamp = "on" if args.tangential_damping else "off"
    # pair_style takes the settings after the model keywords, wall/gran after its mesh list
    model = f"model hertz tangential history rolling_friction {roll}"
    settings = f"tangential_damping {tdamp} limitForce on"
    types = n + 1

    common = []
    a = common.append
    a(f"""# ---- material: types 1..{n} are the size classes, type {types} the deck (docs: scripts/liggghts_screen.py) ----
# Hertz with the particles' E and nu on both sides, as sift's deck contact; restitution per type pair from
# sift's damping at {args.impact_speed_m_s} m/s (sift's damping is of the Kuwabara-Kono kind, its restitution falls with
# size and speed; LIGGGHTS's is constant, so the two agree at that speed); sliding friction; rolling
# friction scaled so that {roll}'s torque R* mu_r' |F_n| is the mean of sift's two, mu_r (R_i + R_j)/2 |F_n|.
fix             m1 all property/global youngsModulus peratomtype {' '.join([f'{c["E"]:.6g}'] * types)}
fix             m2 all property/global poissonsRatio peratomtype {' '.join([f'{c["nu"]:.6g}'] * types)}
{matrix('m3 all property/global coefficientRestitution', e)}
{matrix('m4 all property/global coefficientFriction', mu_s)}
{matrix('m5 all property/global coefficientRollingFriction', mu_r)}
pair_style      gran {model} {settings}
pair_coeff      * *

neighbor        {c['skin']:.6g} bin
neigh_modify    delay 0 every 1 check yes
timestep        {dt:.10g}
fix             integ all nve/sphere
fix             grav all gravity {G} vector 0.0 {gy:.12g} {gz:.12g}

# ---- the deck, its back wall and the two outflow planes: all move with the stroke ----
# s(t) = A sin(2 pi f t) along (0, cos b, sin b); viblin moves C (cos(w t + phi) - cos phi): phi = -pi/2.
# (LIGGGHTS 3.8 prints a spurious "Movement type wiggle requires only (10 + 2*$order) arguments" warning.)
fix             deck all mesh/surface file deck.stl type {types}
fix             back all mesh/surface file back.stl type {types}
fix             under all mesh/surface file under.stl type {types}
fix             end all mesh/surface file end.stl type {types}""")
    for mesh in ("deck", "back", "under", "end"):
        a(f"fix             mv_{mesh} all move/mesh mesh {mesh} viblin axis {axis[0]:.12g} {axis[1]:.12g} {axis[2]:.12g} "
          f"order 1 amplitude {c['A']:.9g} phase {-0.5 * math.pi:.12g} period {1.0 / c['f']:.12g}")
    a(f"""fix             walls all wall/gran {model} mesh n_meshes 2 meshes deck back {settings}

# ---- the feed: sift's classes by mass fraction, {c['rate']:.6g} kg/s, a batch every {insert_every} steps ({insert_every * dt:.4g} s) ----
# sift releases each sphere with its centre over the feed zone (y in [start + R, start + length - R]),
# from dmax/2 to 3 dmax/2 above the drop height, at the inlet speed straight down (-z, deck frame).""")
    for k in range(n):
        a(f"fix             pt{k + 1} all particletemplate/sphere {seeds[k]} atom_type {k + 1} density constant "
          f"{c['rho']:.6g} radius constant {0.5 * c['d'][k]:.9g}")
    a(f"fix             pdd all particledistribution/discrete {seeds[n]} {n} " +
      " ".join(f"pt{k + 1} {c['w'][k]:.9g}" for k in range(n)))
    # all_in keeps the whole sphere in the block: centres in [z0 + R, z1 - R], the largest class exactly
    # sift's band [drop + dmax/2, drop + 3 dmax/2]; a smaller one a little wider (the mean height is the same).
    # The block is fixed in space while sift places each sphere over the zone where the deck is at that
    # instant: a sphere placed at y = R against a back wall that has moved forward by up to A |cos b| would
    # start inside the wall and be shot down the deck at metres per second. So the block starts that far
    # beyond the zone (sift's own feed had this fault once: docs/performance.md).
    shift = c["A"] * abs(math.cos(c["beta"]))
    y0, y1 = c["zone_start"] + shift, c["zone_start"] + c["zone_length"] + shift
    a(f"""region          feedzone block 0 {W:.9g} {y0:.9g} {y1:.9g} {c['drop']:.9g} {c['drop'] + 2 * dmax:.9g} units box
fix             ins all insert/rate/region seed {seeds[n + 1]} distributiontemplate pdd nparticles INF massrate {c['rate']:.9g} &
                insert_every {insert_every} overlapcheck yes all_in yes maxattempt 1000 vel constant 0.0 0.0 {-c['inlet']:.6g} region feedzone

# ---- outflow: sift removes a sphere once its centre is more than R below the bottom face (passed) or past
# y = L (oversize), both in the deck frame. Here two planes moving with the deck do it: under the deck at
# -t - R_min (the finest class's level; a coarser sphere is taken a fraction of a millimetre later, when it
# can no longer touch the plate either) and at y = L. Each writes id, time, diameter, position, velocity of
# every sphere it removes (%4.4g: the time to 1 ms below 10 s).
fix             out_under all massflow/mesh mesh under count once vec_side 0.0 0.0 -1.0 delete_atoms yes writeTime file outflow/under-${{seg}}.txt
fix             out_end all massflow/mesh mesh end count once vec_side 0.0 1.0 0.0 delete_atoms yes writeTime file outflow/end-${{seg}}.txt

# thermo: time, spheres present, kinetic energy, top speed, inserted (count, kg), removed under the deck and
# over its end (counts), the mass present (kg), the spheres of each class present, wall time
variable        t equal step*dt
variable        speed atom sqrt(vx*vx+vy*vy+vz*vz)
compute         vmax all reduce max v_speed
variable        pm atom mass
compute         mbed all reduce sum v_pm""")
    for k in range(n):
        a(f"variable        is{k + 1} atom type=={k + 1}\ncompute         nc{k + 1} all reduce sum v_is{k + 1}")
    per_class = " ".join(f"c_nc{k + 1}" for k in range(n))
    a(f"""thermo_style    custom step v_t atoms ke c_vmax f_ins[1] f_ins[2] f_out_under[2] f_out_end[2] c_mbed {per_class} cpu
thermo_modify   lost ignore norm no
thermo          {nthermo}
restart         {nrestart} restart/screen.a restart/screen.b""")
    (out / "in.common").write_text("# Included by in.screen, in.resume and in.window (scripts/liggghts_screen.py)\n" +
                                   "\n".join(common) + "\n")

    head = f"""# LIGGGHTS 3.8 input for sift case "{c['name']}" on its own perforated, inclined, vibrating deck.
# Written by scripts/liggghts_screen.py; run it with `liggghts_screen.py run DIR` (or `liggghts -in in.screen`
# in DIR; never with -screen none, which crashes LIGGGHTS 3.8 while it reads an STL file). SI units.
variable        final index restart/end.restart   # the state at the end (-var final /dev/null: none)
"""
    upto = f"""variable        nend index {nend}       # last step ({end_time:.6g} s at dt = {dt:.6g} s); -var nend N changes it
"""
    resume = """atom_modify     map array
read_restart    ${restart}
newton          off
communicate     single vel yes
variable        seg equal step      # the outflow files of this leg are named by its first step
include         in.common
"""
    (out / "in.screen").write_text(head + upto + f"""variable        seg index 0
units           si
atom_style      granular
atom_modify     map array
boundary        p f f
newton          off                 # LIGGGHTS: pair gran with contact history needs newton off
communicate     single vel yes      # ghost spheres carry velocities (the dashpots and histories need them)
region          box block 0 {W:.9g} {g['y_lo']:.9g} {g['y_hi']:.9g} {g['z_lo']:.9g} {g['z_top']:.9g} units box
create_box      {types} box
include         in.common
run             ${{nend}} upto
write_restart   ${{final}}
""")
    # on from the newest restart (liggghts_screen.py run --resume) to the same last step
    (out / "in.resume").write_text(head + upto + "variable        restart index restart/screen.a\n" + resume +
                                   "run             ${nend} upto\nwrite_restart   ${final}\n")
    # a window of nwin steps from any restart of this case (bench/liggghts/time_screen.sh times its loop)
    (out / "in.window").write_text(head + "variable        restart index restart/end.restart\n"
                                   "variable        nwin index 1000\n" + resume +
                                   "run             ${nwin}\nwrite_restart   ${final}\n")

    masses = [sphere_mass(c, d) for d in c["d"]]
    meta = {
        "case": c["name"], "time_step_s": dt, "end_time_s": nend * dt, "steps": nend,
        "steady_from_s": c["steady_from"], "feed_rate_kg_s": c["rate"],
        "diameters_mm": [1e3 * d for d in c["d"]], "mass_fractions": c["w"], "particle_mass_kg": masses,
        "aperture_min_mm": 1e3 * min(c["ax"], c["ay"]),
        "deck": {"holes_x": nx, "holes_y": ny, "triangles": ntri, "width_m": W, "length_m": L,
                 "thickness_m": c["t"], "z_under_m": g["z_under"]},
        "insert_every_steps": insert_every, "thermo_every_steps": nthermo, "restart_every_steps": nrestart,
        "impact_speed_for_restitution_m_s": args.impact_speed_m_s, "rolling": roll,
        "tangential_damping": args.tangential_damping,
        "restitution": e, "sliding_friction": mu_s, "rolling_friction": mu_r,
        "seeds": seeds,
    }
    (out / "screen.json").write_text(json.dumps(meta, indent=1) + "\n")
    return meta


def cmd_build(args):
    c = load_case(args.case)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "outflow").mkdir(exist_ok=True)
    (out / "restart").mkdir(exist_ok=True)
    dt = args.time_step_s if args.time_step_s else automatic_time_step(c)
    meta = write_inputs(c, out, dt, args)
    n = len(c["d"])
    print(f"{out}: deck {meta['deck']['holes_x']} x {meta['deck']['holes_y']} holes, {meta['deck']['triangles']} "
          f"triangles; dt {dt:.6g} s, {meta['steps']} steps to {meta['end_time_s']:.6g} s", file=sys.stderr)
    print("restitution at %.3g m/s (class pairs on the diagonal, then against the deck):" % args.impact_speed_m_s,
          file=sys.stderr)
    for k in range(n):
        print(f"  {1e3 * c['d'][k]:5.3g} mm: pair {meta['restitution'][k][k]:.4f}, deck {meta['restitution'][k][n]:.4f}",
              file=sys.stderr)


# ----------------------------------------------------------------------------------------------------
# Running LIGGGHTS
# ----------------------------------------------------------------------------------------------------


def liggghts_command(np_):
    exe = shutil.which("liggghts") or "/usr/bin/liggghts"
    if np_ <= 1:
        return [exe]
    return ["mpirun", "--allow-run-as-root", "-np", str(np_), exe]


def newest_restart(d):
    # the two alternating checkpoints and the state a finished leg ended with (restart/end.restart)
    files = [p for p in (d / "restart").glob("*") if p.name in ("screen.a", "screen.b", "end.restart")
             and p.stat().st_size > 0]
    return max(files, key=lambda p: p.stat().st_mtime) if files else None


def cmd_run(args):
    d = Path(args.dir)
    meta = json.loads((d / "screen.json").read_text())
    extra = []
    if args.end_time is not None:
        extra += ["-var", "nend", str(round(args.end_time / meta["time_step_s"]))]
    if args.resume:
        r = Path(args.restart) if args.restart else newest_restart(d)
        if r is None:
            sys.exit(f"{d}: no restart to resume from")
        # a copy: the run overwrites screen.a/b in turn, and the one it started from must stay readable
        start = d / "restart" / "start.restart"
        shutil.copyfile(r, start)
        cmd = liggghts_command(args.np) + ["-in", "in.resume", "-var", "restart", "restart/start.restart"]
    else:
        # a fresh run: the records and logs of an earlier one would be read as this run's
        for old in list((d / "outflow").glob("*.txt*")) + list(d.glob("log.*")) + list(d.glob("screen.*.out")):
            old.unlink()
        cmd = liggghts_command(args.np) + ["-in", "in.screen"]
    k = len(list(d.glob("log.*")))
    cmd += ["-log", f"log.{k}"] + extra
    print("cd %s && %s > screen.%d.out" % (d, " ".join(cmd), k), file=sys.stderr)
    with open(d / f"screen.{k}.out", "w") as f:
        return subprocess.call(cmd, cwd=d, stdout=f, stderr=subprocess.STDOUT)


# ----------------------------------------------------------------------------------------------------
# The outflow records as sift's % passing
# ----------------------------------------------------------------------------------------------------


def read_outflow(d, meta):
    """Outflow rows (time, class, kind, y) of every leg. A leg's files are named by the step it began at
    (0 for the first, the restart's step for a resumed one); a leg that was killed wrote rows past the
    restart the next leg began from, and those are replaced by the next leg's."""
    dt = meta["time_step_s"]
    diam = meta["diameters_mm"]
    legs = {}
    for p in glob.glob(str(d / "outflow" / "*-*.txt*")):
        m = re.match(r"(under|end)-(\d+)\.txt(\.\d+)?$", os.path.basename(p))
        if m:
            legs.setdefault(int(m.group(2)), []).append((m.group(1), p))
    starts = sorted(legs)
    rows = []
    for i, s in enumerate(starts):
        t_next = starts[i + 1] * dt if i + 1 < len(starts) else math.inf
        for kind, p in legs[s]:
            with open(p) as f:
                for line in f:
                    if line.startswith("#") or not line.strip():
                        continue
                    v = line.split()
                    t, dia, y = float(v[1]), 1e3 * float(v[2]), float(v[4])
                    if t >= t_next - 0.5 * dt:
                        continue
                    k = min(range(len(diam)), key=lambda j: abs(diam[j] - dia))
                    if abs(diam[k] - dia) > 0.01 * diam[k]:
                        raise SystemExit(f"{p}: diameter {dia} mm is no class of the case")
                    rows.append((t, k, "undersize" if kind == "under" else "oversize", y))
    rows.sort()
    return rows


def dispersed_wilson(p, n, disp):
    """stats/attempt_stats.cpp dispersed_wilson_interval: Wilson's interval with n / dispersion trials."""
    if not n > 0:
        return 0.0, 1.0
    n = n / max(1.0, disp)
    z2 = Z95 * Z95
    centre = (p + z2 / (2 * n)) / (1 + z2 / n)
    half = Z95 / (1 + z2 / n) * math.sqrt(p * (1 - p) / n + z2 / (4 * n * n))
    return max(0.0, centre - half), min(1.0, centre + half)


def passing(meta, rows, t0, t1, t_reached=None):
    """% passing per class over [t0, t1) exactly as sift's compute_passing: among the particles of the
    class that left in the window (passed through the deck or over its end), the passed mass over the
    leaving mass (one mass per class, so a count ratio); its dispersion from the window cut into 10 equal
    blocks of leaving time (up to the last particle leaving in it); Wilson's interval with the leaving
    count divided by the dispersion."""
    nc = len(meta["diameters_mm"])
    win = [r for r in rows if t0 <= r[0] < t1]
    t_end = max([t0] + [r[0] for r in win])
    span = t_end - t0
    out = []
    for k in range(nc):
        mine = [r for r in win if r[1] == k]
        n_all = len(mine)
        n_pass = sum(1 for r in mine if r[2] == "undersize")
        p = n_pass / n_all if n_all else 0.0
        blocks = [[0, 0] for _ in range(PASSING_BLOCKS)]
        for r in mine:
            if span > 0:
                b = min(PASSING_BLOCKS - 1, math.floor((r[0] - t0) / span * PASSING_BLOCKS))
                blocks[b][0] += 1
                blocks[b][1] += r[2] == "undersize"
        chi2, used = 0.0, 0
        for left, passed in blocks:
            if left <= 0:
                continue
            used += 1
            e = left * p
            if 0 < p < 1:
                chi2 += (passed - e) ** 2 / (e * (1 - p))
        disp = max(1.0, chi2 / (used - 1)) if used >= 2 else 1.0
        lo, hi = dispersed_wilson(p, n_all, disp)
        out.append({"diameter_mm": meta["diameters_mm"][k], "leaving_count": n_all, "passed_count": n_pass,
                    "percent_passing": 100 * p, "percent_passing_ci_low": 100 * lo,
                    "percent_passing_ci_high": 100 * hi, "passing_dispersion": disp})
    masses = meta["particle_mass_kg"]
    leaving_mass = sum(masses[r[1]] for r in win)
    window = min(t1, t_reached) - t0 if t_reached is not None else (t1 - t0 if math.isfinite(t1) else span)
    rate = leaving_mass / window if window > 0 else float("nan")
    return out, {"window_s": window, "outflow_rate_kg_s": rate, "feed_rate_kg_s": meta["feed_rate_kg_s"],
                 "outflow_to_feed": rate / meta["feed_rate_kg_s"] if meta["feed_rate_kg_s"] > 0 else None,
                 "steady_within_5_percent": abs(rate / meta["feed_rate_kg_s"] - 1) <= 0.05
                 if meta["feed_rate_kg_s"] > 0 and window > 0 else False}


def thermo_rows(text):
    """(step, time, atoms, ...) rows of every thermo table in a LIGGGHTS log or screen output."""
    rows, header = [], None
    for line in text.splitlines():
        w = line.split()
        if w and w[0] == "Step":
            header = w
            continue
        if header and w and len(w) == len(header) and re.fullmatch(r"-?\d+", w[0]):
            try:
                rows.append(dict(zip(header, [float(x) for x in w])))
            except ValueError:
                header = None
        elif header and w and w[0] == "Loop":
            header = None
    return rows


def cmd_passing(args):
    d = Path(args.dir)
    meta = json.loads((d / "screen.json").read_text())
    rows = read_outflow(d, meta)
    t0 = args.t0 if args.t0 is not None else meta["steady_from_s"]
    thermo = []
    for p in sorted(d.glob("log.*")):
        thermo += thermo_rows(p.read_text(errors="replace"))
    t_reached = max([r["t"] for r in thermo if "t" in r] + [r[0] for r in rows] + [0.0])
    # records carry the time after their step: every one of a run to t_reached has t <= t_reached
    t1 = args.t1 if args.t1 is not None else t_reached + 0.5 * meta["time_step_s"]
    classes, window = passing(meta, rows, t0, t1, t_reached)
    last = max(thermo, key=lambda r: r["Step"]) if thermo else {}
    res = {"code": "LIGGGHTS 3.8", "case": meta["case"], "time_step_s": meta["time_step_s"],
           "window": [t0, min(t1, t_reached)], "simulated_time_reached_s": t_reached,
           "on_deck_at_end": int(last.get("Atoms", -1)), "inserted": int(last.get("ins[1]", -1)),
           "on_deck_mass_kg": last.get("mbed"),
           "on_deck_by_class": [int(last[f"nc{k + 1}"]) if f"nc{k + 1}" in last else None
                                for k in range(len(meta["diameters_mm"]))],
           "outflow_records": len(rows), "classes": classes, "steady_window": window}
    print(json.dumps(res, indent=1))


def cmd_compare(args):
    lg = json.loads(Path(args.liggghts).read_text())
    sf = json.loads(Path(args.sift).read_text())
    sc = {round(c["diameter_mm"], 4): c for c in sf["classes"]}
    print("| class (mm) | sift % passing [95 %] (leaving) | LIGGGHTS % passing [95 %] (leaving) | LIGGGHTS − sift (pp) |")
    print("|---|---|---|---|")
    for c in lg["classes"]:
        s = sc.get(round(c["diameter_mm"], 4))
        if s is None:
            continue

        def cell(x):
            return (f"{x['percent_passing']:.1f} [{x['percent_passing_ci_low']:.1f}, "
                    f"{x['percent_passing_ci_high']:.1f}] ({x['leaving_count']})")
        print(f"| {c['diameter_mm']:g} | {cell(s)} | {cell(c)} | {c['percent_passing'] - s['percent_passing']:+.1f} |")


# ----------------------------------------------------------------------------------------------------
# Spheres resting on the static deck: the mesh seams and edges against the hand value
# ----------------------------------------------------------------------------------------------------


def rest_overlap(c, r):
    """Static Hertz overlap of a sphere of radius r resting on a flat face under vertical gravity:
    m g = (2/3) Y~ sqrt(R) xi^{3/2} (sift's law against the deck, LIGGGHTS's with E* = E / (2 (1 - nu^2)))."""
    m = c["rho"] * 4.0 / 3.0 * math.pi * r**3
    return (m * G / (2.0 / 3.0 * c["E"] / (1 - c["nu"] ** 2) * math.sqrt(r))) ** (2.0 / 3.0)


def rest_in_hole(c, r):
    """A sphere wider than a square hole resting on its four top rim edges: centre height h above the top
    face, each edge at distance R - xi from the centre, sum of the vertical parts of the four edge forces =
    m g (each edge a Hertz contact with R* = R, as a plane in both codes). Bisection on xi."""
    a = c["ax"]
    m = c["rho"] * 4.0 / 3.0 * math.pi * r**3
    k = 2.0 / 3.0 * c["E"] / (1 - c["nu"] ** 2) * math.sqrt(r)
    lo, hi = 0.0, 0.2 * r
    for _ in range(200):
        xi = 0.5 * (lo + hi)
        dist = r - xi
        h = math.sqrt(dist * dist - (0.5 * a) ** 2)
        fz = 4 * k * xi**1.5 * h / dist
        lo, hi = (xi, hi) if fz < m * G else (lo, xi)
    return math.sqrt((r - xi) ** 2 - (0.5 * a) ** 2)


def cmd_rest(args):
    c = load_case(args.case)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    deck, nx, ny = deck_stl(c)
    deck.write(out / "deck.stl")
    hx, hy = deck_lattice(c)
    # the largest class that a bar can carry alone, and the largest of all (it rests in a hole if it cannot pass)
    d_bar = max(d for d in c["d"] if d <= c["bx"] + 1e-12) if any(d <= c["bx"] for d in c["d"]) else min(c["d"])
    d_big = max(c["d"])
    # (label, diameter, x, y): each sphere over its own hole row j (three rows apart) so none touches another
    xb = 0.5 * (hx[0][1] + hx[1][0]) if len(hx) > 1 else 0.5 * (hx[0][1] + c["W"])  # middle of a bar along y
    xm = 0.5 * (hx[0][0] + hx[0][1])  # middle of hole column 0
    def bar_y(j):  # middle of the bar between rows j and j + 1
        return 0.5 * (hy[j][1] + hy[j + 1][0])
    def row_y(j):
        return 0.5 * (hy[j][0] + hy[j][1])
    want = [
        # the mesh is a grid of cells cut at every hole edge, each cell two triangles
        ("bar crossing, cell centre (on its diagonal)", d_bar, xb, bar_y),
        ("bar along x over a hole column, cell centre", d_bar, xm, bar_y),
        ("bar along y beside a hole, cell centre", d_bar, xb, row_y),
        ("bar along y, 10 um from a cell edge", d_bar, xb, lambda j: hy[j][0] + 1e-5),
        ("periodic seam x = 0 on a cell edge (a vertex)", d_bar, 0.0, lambda j: hy[j][0]),
        ("periodic seam x = 0, 20 um inside", d_bar, 2e-5, row_y),
        ("periodic seam x = W, 20 um inside", d_bar, c["W"] - 2e-5, row_y),
        ("0.2 mm from a rim, centre over the bar", d_bar, hx[0][0] - 0.2e-3, row_y),
    ]
    if d_big > min(c["ax"], c["ay"]):
        want.append(("in a hole, on its four rim edges", d_big, xm, row_y))
    if 3 * len(want) + 2 > len(hy):
        sys.exit(f"{len(hy)} hole rows are too few for {len(want)} resting spheres three rows apart")
    spots = [(label, d, x, yf(2 + 3 * k)) for k, (label, d, x, yf) in enumerate(want)]
    expected = [0.5 * d - rest_overlap(c, 0.5 * d) for (_, d, _, _) in spots]
    if d_big > min(c["ax"], c["ay"]):
        expected[-1] = rest_in_hole(c, 0.5 * d_big)
    n_sph = len(spots)
    # one type per sphere so the diameters need no template; all share the case's material
    types = n_sph + 1
    # The sphere in a hole rests on four rim edges whose normals lean away from the vertical: a tangential
    # force locked in while it settled would carry part of its weight (up to mu_s of each normal force), so
    # its height would depend on how it landed. Frictionless there, the height is the normal law's alone.
    friction = [[c["mu_s"]] * types for _ in range(types)]
    if d_big > min(c["ax"], c["ay"]):
        friction[n_sph - 1][types - 1] = friction[types - 1][n_sph - 1] = 0.0
    E = " ".join([f"{c['E']:.6g}"] * types)
    nu = " ".join([f"{c['nu']:.6g}"] * types)
    lines = [f"""# Spheres resting on the static deck of case "{c['name']}" (scripts/liggghts_screen.py rest)
units           si
atom_style      granular
atom_modify     map array
boundary        p f f
newton          off
communicate     single vel yes
region          box block 0 {c['W']:.9g} -0.005 {c['L'] + 0.01:.9g} -0.02 0.03 units box
create_box      {types} box
fix             m1 all property/global youngsModulus peratomtype {E}
fix             m2 all property/global poissonsRatio peratomtype {nu}
{matrix('m3 all property/global coefficientRestitution', [[0.3] * types] * types)}
{matrix('m4 all property/global coefficientFriction', friction)}
{matrix('m5 all property/global coefficientRollingFriction', [[c['mu_r']] * types] * types)}
pair_style      gran model hertz tangential history rolling_friction epsd2 limitForce on
pair_coeff      * *
neighbor        {c['skin']:.6g} bin
neigh_modify    delay 0
timestep        2e-6
fix             deck all mesh/surface file deck.stl type {types}
fix             walls all wall/gran model hertz tangential history rolling_friction epsd2 mesh n_meshes 1 meshes deck limitForce on
fix             integ all nve/sphere
fix             grav all gravity {G} vector 0.0 0.0 -1.0"""]
    for k, (label, d, x, y) in enumerate(spots):
        lines.append(f"create_atoms    {k + 1} single {x:.9g} {y:.9g} {0.5 * d + 2e-6:.9g} units box   # {label}")
        lines.append(f"set             atom {k + 1} diameter {d:.9g} density {c['rho']:.6g}")
    zs = " ".join(f"v_z{k + 1}" for k in range(n_sph))
    for k in range(n_sph):
        lines.append(f"variable        z{k + 1} equal z[{k + 1}]")
    lines.append(f"""thermo_style    custom step ke {zs}
thermo_modify   format float %.9g
thermo          25000
run             100000""")
    (out / "in.rest").write_text("\n".join(lines) + "\n")
    (out / "rest.json").write_text(json.dumps({"spots": [list(s) for s in spots], "expected_height_m": expected},
                                              indent=1) + "\n")
    if not args.run:
        print(f"{out}: in.rest written; run `liggghts -in in.rest -log log.rest > rest.out` there", file=sys.stderr)
        return 0
    with open(out / "rest.out", "w") as f:
        rc = subprocess.call(liggghts_command(1) + ["-in", "in.rest", "-log", "log.rest"], cwd=out, stdout=f,
                             stderr=subprocess.STDOUT)
    if rc != 0:
        sys.exit(f"LIGGGHTS failed ({rc}); see {out}/rest.out")
    rows = thermo_rows((out / "log.rest").read_text())
    last = rows[-1]
    res = []
    for k, (label, d, x, y) in enumerate(spots):
        z = last[f"z{k + 1}"]  # LIGGGHTS drops the v_ of a variable in thermo headers
        res.append({"spot": label, "diameter_mm": 1e3 * d, "x_mm": 1e3 * x, "y_mm": 1e3 * y,
                    "height_um": 1e6 * z, "expected_um": 1e6 * expected[k],
                    "difference_um": 1e6 * (z - expected[k]),
                    "overlap_um": 1e6 * (0.5 * d - z), "expected_overlap_um": 1e6 * (0.5 * d - expected[k])})
    print(json.dumps({"kinetic_energy_J": last.get("KinEng"), "spheres": res}, indent=1))
    return 0


# ----------------------------------------------------------------------------------------------------
# Particle-steps per second of a LIGGGHTS run
# ----------------------------------------------------------------------------------------------------


def cmd_loop_rate(args):
    """Particle-steps/s of the K-th `run` of a log: the sum over its steps of the spheres present
    (the thermo rows' atom counts, trapezoidal between rows) over its Loop time."""
    text = Path(args.log).read_text(errors="replace")
    runs, cur = [], []
    header = None
    for line in text.splitlines():
        w = line.split()
        if w and w[0] == "Step":
            header, cur = w, []
            continue
        if w and w[0] == "Loop" and "time" in w[1:2]:
            # Loop time of T on P procs for N steps with M atoms
            runs.append({"loop_s": float(w[3]), "procs": int(w[5]), "steps": int(w[8]), "rows": cur})
            header = None
            continue
        if header and w and len(w) == len(header) and re.fullmatch(r"-?\d+", w[0]):
            cur.append(dict(zip(header, [float(x) for x in w])))
    if not runs:
        sys.exit(f"{args.log}: no Loop time line")
    r = runs[args.run_index]
    rows = sorted(r["rows"], key=lambda x: x["Step"])
    ps = 0.0
    for a, b in zip(rows, rows[1:]):
        ps += 0.5 * (a["Atoms"] + b["Atoms"]) * (b["Step"] - a["Step"])
    covered = rows[-1]["Step"] - rows[0]["Step"] if rows else 0
    mean = ps / covered if covered else (rows[0]["Atoms"] if rows else 0)
    if covered != r["steps"]:
        ps = mean * r["steps"]  # thermo rows at the run's ends are always printed; guard anyway
    print(json.dumps({"loop_time_s": r["loop_s"], "procs": r["procs"], "steps": r["steps"],
                      "mean_particles": mean, "particle_steps": ps,
                      "particle_steps_per_s": ps / r["loop_s"] if r["loop_s"] > 0 else None}, indent=1))


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="cmd", required=True)
    b = sub.add_parser("build", help="write the deck STL and the LIGGGHTS inputs of a case")
    b.add_argument("case")
    b.add_argument("-o", "--out", required=True)
    b.add_argument("--end-time", type=float, help="simulated end (s; default the case's run.end_time_s)")
    b.add_argument("--time-step-s", type=float, help="default: sift's automatic step for the case")
    b.add_argument("--impact-speed-m-s", type=float, default=0.5,
                   help="speed at which LIGGGHTS's constant restitution is matched to sift's (default 0.5, the "
                        "speed the cases' damping_s was chosen at)")
    b.add_argument("--rolling", choices=["epsd2", "cdt"], default="epsd2")
    b.add_argument("--tangential-damping", action="store_true",
                   help="keep LIGGGHTS's tangential dashpot (sift's Mindlin law has none; default off)")
    b.add_argument("--checkpoint-every-s", type=float, default=0.5, help="write_restart interval (s)")
    b.add_argument("--seed", type=int, help="default: the case's run.seed")
    b.set_defaults(fn=cmd_build)
    r = sub.add_parser("run", help="run LIGGGHTS in a built folder")
    r.add_argument("dir")
    r.add_argument("--np", type=int, default=1)
    r.add_argument("--resume", action="store_true", help="continue from the newest restart")
    r.add_argument("--restart", help="with --resume: this restart instead of the newest (e.g. the other of "
                                     "restart/screen.a and .b when the newest was cut off while written)")
    r.add_argument("--end-time", type=float)
    r.set_defaults(fn=cmd_run)
    q = sub.add_parser("passing", help="% passing per class from the outflow records (JSON)")
    q.add_argument("dir")
    q.add_argument("--t0", type=float, help="window start (s; default the case's steady_from_s)")
    q.add_argument("--t1", type=float, help="window end (s; default the end of the run)")
    q.set_defaults(fn=cmd_passing)
    c = sub.add_parser("compare", help="Markdown table of LIGGGHTS against `sift attempts --json`")
    c.add_argument("liggghts")
    c.add_argument("sift")
    c.set_defaults(fn=cmd_compare)
    s = sub.add_parser("rest", help="spheres resting on the static deck against the hand value")
    s.add_argument("case")
    s.add_argument("-o", "--out", required=True)
    s.add_argument("--run", action="store_true")
    s.set_defaults(fn=cmd_rest)
    lr = sub.add_parser("loop-rate", help="particle-steps/s of one run of a LIGGGHTS log (JSON)")
    lr.add_argument("log")
    lr.add_argument("--run-index", type=int, default=-1, help="which `run` of the log (default the last)")
    lr.set_defaults(fn=cmd_loop_rate)
    a = p.parse_args()
    sys.exit(a.fn(a) or 0)


if __name__ == "__main__":
    main()
