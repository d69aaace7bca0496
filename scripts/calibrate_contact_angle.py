#!/usr/bin/env python3
"""Measure theta(s_fw/s_ff) with 2D sessile drops (docs/theory.md §7.5, 11.6).

The ratio s_fw/s_ff cannot be set directly: ``Physics(contact_angle=...)``
is mapped to a ratio by the core (the mean-field law 0.5 (1 + cos theta)
while ``CONTACT_ANGLE_TABLE`` is empty, the table afterwards). This script
therefore requests angles, reads the ratio the engine actually used from
``sim.iif_strengths``, relaxes the drop for --t-end capillary times
(no gravity, mu = 0.01 Pa s) and measures the angle with
``dropsph.wetting.fit_contact_angle`` (circle fit to the free-surface
particles more than 2h above the wall), averaged over the last capillary
time. It prints ``CONTACT_ANGLE_TABLE`` lines in Rust syntax, ordered by
increasing ratio (decreasing theta), as src/physics/surface_tension/iif.rs expects.

--start requested (default) starts each drop as the cap of the requested
angle (``scenes.sessile_drop``); --start 90 (or any angle) starts every
drop from the same cap, so the measured angle is the response to s_fw
alone and not a memory of the initial shape (see docs/calibration.md).

Example::

    RAYON_NUM_THREADS=1 python scripts/calibrate_contact_angle.py --angles 45,60,90,120,150 --start 90
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from typing import Any, Dict, Optional

import numpy as np

import dropsph
from dropsph import scenes
from dropsph.wetting import contact_angle_details


def sessile_scene(requested: float, start: Optional[float], n: int, radius: float, kernel: str, ratio: float,
                  physics: Dict[str, Any]) -> dropsph.Scene:
    dx = radius / n
    sc = scenes.sessile_drop(2, radius, dx, contact_angle=requested, kernel=kernel, smoothing_ratio=ratio, **physics)
    if start is None or start == requested:
        return sc
    geo = scenes.sessile_drop(2, radius, dx, contact_angle=start, kernel=kernel, smoothing_ratio=ratio, **physics)
    meta = dict(geo.meta, contact_angle=requested, start_angle=start)
    return dropsph.Scene(2, dx, geo.fluid_positions, wall_positions=geo.wall_positions, kernel=kernel,
                         smoothing_ratio=ratio, rest_density=sc.rest_density, physics=sc.physics,
                         name="sessile_drop_2d", meta=meta)


def measure(scene: dropsph.Scene, t_end: float, average: float = 1.0, chunk: float = 0.25,
            verbose: bool = False) -> Dict[str, Any]:
    sim = dropsph.Simulation(scene)
    tc = scene.meta["capillary_time"]
    s_ff, s_fw = sim.iif_strengths
    out: Dict[str, Any] = dict(ratio=s_fw / s_ff, s_ff=s_ff, s_fw=s_fw, error=None)
    ts, th, thc = [], [], []
    k = 0
    try:
        while sim.time < t_end * tc * (1 - 1e-9):
            k += 1
            sim.run(min(k * chunk, t_end) * tc)
            d = contact_angle_details(sim)
            ts.append(sim.time / tc)
            th.append(d["theta"])
            thc.append(d["theta_cap"])
            if verbose:
                print(f"    t = {ts[-1]:.2f} tau theta = {th[-1]:.1f} (cap {thc[-1]:.1f})", file=sys.stderr, flush=True)
    except (dropsph.StabilityError, dropsph.DivergenceError) as exc:
        out["error"] = f"{type(exc).__name__} at t = {sim.time / tc:.2f} tau: {str(exc).splitlines()[0]}"
    if ts:
        t, a, c = np.array(ts), np.array(th), np.array(thc)
        sel = t >= t[-1] - average - 1e-9
        nf = sim.n_fluid
        out.update(theta=float(a[sel].mean()), theta_std=float(a[sel].std()), theta_cap=float(c[sel].mean()),
                   t_end=float(t[-1]), steps=sim.steps,
                   v_max=float(np.linalg.norm(np.asarray(sim.velocities)[:nf], axis=1).max()))
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--angles", default="45,60,75,90,105,120,135", help="requested angles in degrees")
    ap.add_argument("--start", default="requested", help="'requested' or an initial cap angle in degrees")
    ap.add_argument("--resolution", type=int, default=15, help="R/dx of the equal-area circle")
    ap.add_argument("--radius", type=float, default=1e-3, help="R in m")
    ap.add_argument("--kernel", default="cubic", choices=("cubic", "wendland"))
    ap.add_argument("--ratio", type=float, default=1.3, help="h/dx")
    ap.add_argument("--t-end", type=float, default=5.0, help="relaxation in capillary times (docs/theory.md section 11.6: 5)")
    ap.add_argument("--physics", default="{}", help="JSON of extra Physics options")
    ap.add_argument("--json", help="write the raw results here")
    ap.add_argument("-v", "--verbose", action="store_true")
    a = ap.parse_args(argv)
    start = None if a.start == "requested" else float(a.start)
    physics = json.loads(a.physics)
    rows = []
    print(f"# 2D sessile drops, {a.kernel} h/dx = {a.ratio}, R/dx = {a.resolution}, R = {a.radius} m, "
          f"t_end = {a.t_end} tau_cap, start = {a.start}, physics = {physics}", flush=True)
    for ang in (float(x) for x in a.angles.split(",")):
        t0 = time.time()
        r = measure(sessile_scene(ang, start, a.resolution, a.radius, a.kernel, a.ratio, physics), a.t_end,
                    verbose=a.verbose)
        r.update(requested=ang, start=ang if start is None else start, wall_s=time.time() - t0)
        rows.append(r)
        if "theta" in r:
            print(f"  requested {ang:5.1f} deg: s_fw/s_ff = {r['ratio']:.4f} -> theta = {r['theta']:6.1f} deg "
                  f"(+-{r['theta_std']:.1f}; cap check tan(theta/2) = 2H/B: {r['theta_cap']:.1f}) "
                  f"at t = {r['t_end']:.2f} tau, |v|max = {r['v_max']:.2e} m/s"
                  + (f"  ** {r['error']}" if r["error"] else "") + f" [{r['wall_s']:.0f} s]", flush=True)
        else:
            print(f"  requested {ang:5.1f} deg: s_fw/s_ff = {r['ratio']:.4f} -> no measurement: {r['error']}",
                  flush=True)
    good = sorted((r for r in rows if "theta" in r and not r["error"]), key=lambda r: r["ratio"])
    thetas = [r["theta"] for r in good]
    monotone = all(b < a for a, b in zip(thetas, thetas[1:]))
    print("\n// CONTACT_ANGLE_TABLE lines (src/physics/surface_tension/iif.rs): (s_fw/s_ff, theta in degrees), theta decreasing")
    comment = "" if monotone else "// NOT USABLE (theta is not strictly decreasing in the ratio): "
    for r in good:
        print(f"    {comment}({r['ratio']:.4f}, {r['theta']:.1f}), // requested {r['requested']:g}, "
              f"start {r['start']:g}, R/dx = {a.resolution}, {a.t_end:g} tau_cap")
    for r in rows:
        if r["error"]:
            print(f"    // ratio {r['ratio']:.4f} (requested {r['requested']:g}): {r['error']}")
    if a.json:
        with open(a.json, "w") as fh:
            json.dump(rows, fh, indent=1, default=float)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
