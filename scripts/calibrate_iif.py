#!/usr/bin/env python3
"""Re-measure the IIF calibration factor kappa (docs/theory.md §7.4).

For each (kernel, dim, h/dx) static drops of several radii R = n dx are
relaxed without gravity (mu = 0.01 Pa s) until t >= --t-min capillary times
and |v|max < 0.01 sqrt(sigma/(rho R)) (or --t-max is reached). The mean
interior pressure p_in (particles within R/2 of the centroid, averaged over
the last capillary time) is fitted as

    p_in = p_inf + k sigma_num / R,        k = 1 (2D), 2 (3D)

at a fixed dx, so the IIF bulk-pressure offset p_inf (docs/theory.md §7.3, which
scales with sigma/h) is the same for every radius and only the slope is
used. The strengths are linear in kappa, so

    kappa_new = kappa_current * sigma / sigma_num

where kappa_current = s_ff / s0 is read from the running engine. The table
lines are printed in the Rust syntax of ``CALIBRATION`` in
src/physics/surface_tension/iif.rs. A fit that is not a usable calibration (sigma_num
<= 0, or a poor straight line) is printed commented out, with the reason.

The same relaxed drops also give the energy route: the potential energy
E = E_IIF + E_EOS (pair potential s h phi plus the Tait internal energy) is
fitted as E = N e_bulk + gamma S (S the perimeter in 2D, the area in 3D),
and kappa_energy = kappa_current * sigma / gamma is printed as a second set
of lines. docs/calibration.md explains why the two routes disagree.

Examples::

    RAYON_NUM_THREADS=1 python scripts/calibrate_iif.py --kernel cubic --dim 2
    RAYON_NUM_THREADS=1 python scripts/calibrate_iif.py --kernel all --dim 3 --radii 6,8,10
    RAYON_NUM_THREADS=1 python scripts/calibrate_iif.py --kernel cubic --dim 2 --radii 10,15,20 \\
        --init hex --physics '{"gradient_correction": true}' --json out.json

``--init rings`` (default) uses ``dropsph.scenes.static_drop`` (concentric
rings); ``--init hex`` starts from a hexagonal (2D) or fcc (3D) lattice of
the same number density 1/dx^D cut to the sphere, whose bulk is already in
the crystal arrangement the IIF drives the rings into (see
docs/calibration.md).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from typing import Any, Dict, List

import numpy as np

import dropsph
from dropsph import analysis, scenes

KERNEL_RUST = {"cubic": "KernelKind::CubicSpline", "wendland": "KernelKind::WendlandC2"}
DEFAULT_RADII = {2: (15, 25, 40), 3: (6, 8, 10)}
DEFAULT_DX = {2: 5e-5, 3: 1e-4}


def mean_field_strength(sigma: float, dx: float, h: float, dim: int) -> float:
    """s0 of docs/theory.md §7.2 (same formula as the core)."""
    ratio = dx / h
    if dim == 2:
        return 31.5 * sigma * ratio**4
    return 280.0 / (11.0 * math.pi) * sigma * dx * ratio**5


def lattice_points(dim: int, radius: float, dx: float) -> np.ndarray:
    """Hexagonal (2D) or fcc (3D) lattice of number density 1/dx^dim inside
    the sphere of the given radius, centred on its centroid."""
    if dim == 2:
        a = dx * math.sqrt(2 / math.sqrt(3))
        b = a * math.sqrt(3) / 2
        ny, nx = int(radius / b) + 2, int(radius / a) + 2
        rows = []
        for j in range(-ny, ny + 1):
            xs = 0.5 * a * (j % 2) + a * np.arange(-nx, nx + 1)
            rows.append(np.stack([xs, np.full_like(xs, j * b)], axis=1))
        pts = np.concatenate(rows)
    else:
        L = dx * 4 ** (1 / 3)
        n = int(radius / L) + 2
        base = np.array([[0, 0, 0], [0.5, 0.5, 0], [0.5, 0, 0.5], [0, 0.5, 0.5]])
        g = np.arange(-n, n + 1)
        cells = np.stack(np.meshgrid(g, g, g, indexing="ij"), -1).reshape(-1, 3)
        pts = ((cells[:, None, :] + base[None]) * L).reshape(-1, 3)
    pts = pts[np.linalg.norm(pts, axis=1) <= radius]
    return pts - pts.mean(axis=0)


def build(dim: int, n: int, dx: float, kernel: str, ratio: float, sigma: float, init: str,
          physics: Dict[str, Any]) -> dropsph.Scene:
    sc = scenes.static_drop(dim, n * dx, dx, surface_tension=sigma, viscosity=physics.pop("viscosity", 0.01),
                            kernel=kernel, smoothing_ratio=ratio, **physics)
    if init == "hex":
        pts = lattice_points(dim, n * dx, dx)
        vol = math.pi * (n * dx) ** 2 if dim == 2 else 4 / 3 * math.pi * (n * dx) ** 3
        sc = dropsph.Scene(dim, dx, pts, fluid_masses=np.full(len(pts), sc.rest_density * vol / len(pts)),
                           kernel=kernel, smoothing_ratio=ratio, rest_density=sc.rest_density,
                           physics=sc.physics, name=f"lattice_drop_{dim}d", meta=sc.meta)
    return sc


def settle(scene: dropsph.Scene, t_min: float, t_max: float, chunk: float = 0.25, average: float = 1.0,
           verbose: bool = False) -> Dict[str, Any]:
    """Run to t >= t_min tau_cap and |v|max below the 7.4 threshold (or
    t_max); p_in is averaged over the last ``average`` tau_cap."""
    sim = dropsph.Simulation(scene)
    meta = scene.meta
    tc, R = meta["capillary_time"], meta["radius"]
    v_tol = 0.01 * math.sqrt(meta["sigma"] / (scene.rest_density * R))
    ts: List[float] = []
    ps: List[float] = []
    k = 0
    vmax = math.inf
    while True:
        k += 1
        sim.run(k * chunk * tc)
        nf = sim.n_fluid
        vmax = float(np.linalg.norm(np.asarray(sim.velocities)[:nf], axis=1).max())
        ts.append(sim.time / tc)
        ps.append(analysis.mean_interior_pressure(sim))
        if verbose:
            print(f"    t = {ts[-1]:.2f} tau  p_in = {ps[-1]:.2f} Pa  |v|max/tol = {vmax / v_tol:.2f}",
                  file=sys.stderr, flush=True)
        if (ts[-1] >= t_min - 1e-9 and vmax < v_tol) or ts[-1] >= t_max - 1e-9:
            break
    t_arr, p_arr = np.array(ts), np.array(ps)
    sel = t_arr >= t_arr[-1] - average - 1e-9
    nf = sim.n_fluid
    x = np.asarray(sim.positions)[:nf]
    cov = np.cov((x - x.mean(axis=0)).T, bias=True)
    eig = np.linalg.eigvalsh(cov)
    rho = np.asarray(sim.densities)[:nf]
    m = np.asarray(sim.masses)[:nf]
    volume = float(np.sum(m / rho))
    surface = 2 * math.sqrt(math.pi * volume) if scene.dim == 2 else (36 * math.pi * volume**2) ** (1 / 3)
    return dict(p_in=float(p_arr[sel].mean()), p_std=float(p_arr[sel].std()), t_end=float(t_arr[-1]),
                settled=bool(vmax < v_tol), v_over_tol=vmax / v_tol, steps=sim.steps, n_particles=nf,
                s_ff=float(sim.iif_strengths[0]), sound_speed=sim.sound_speed,
                aspect=float(math.sqrt(eig[-1] / eig[0])), volume=volume, surface=surface,
                e_iif=float(sim._engine.surface_energy()), e_eos=eos_energy(rho, m, sim.sound_speed, scene.rest_density),
                e_kin=sim.kinetic_energy())


def eos_energy(rho: np.ndarray, m: np.ndarray, c0: float, rho0: float) -> float:
    """sum m e(rho) with e = int_rho0^rho p/rho'^2 drho' for the Tait EOS (gamma = 7)."""
    B = rho0 * c0 * c0 / 7
    e = B * ((rho**6 - rho0**6) / (6 * rho0**7) + 1 / rho - 1 / rho0)
    return float(np.sum(m * e))


def energy_fit(rows) -> Dict[str, float]:
    """Energy route: E_IIF + E_EOS = N e_bulk + gamma * S over the radii
    (S = perimeter in 2D, area in 3D, from the SPH volume sum m/rho)."""
    N = np.array([r["n_particles"] for r in rows], dtype=float)
    S = np.array([r["surface"] for r in rows])
    E = np.array([r["e_iif"] + r["e_eos"] for r in rows])
    A = np.stack([N, S], axis=1)
    (e_bulk, gamma), *_ = np.linalg.lstsq(A, E, rcond=None)
    res = E - A @ np.array([e_bulk, gamma])
    return dict(e_bulk=float(e_bulk), gamma=float(gamma),
                max_rel_residual=float(np.abs(res / (gamma * S)).max()) if gamma != 0 else float("nan"))


def calibrate(kernel: str, dim: int, ratio: float, radii, dx: float, sigma: float, init: str,
              physics: Dict[str, Any], t_min: float, t_max: float, verbose: bool) -> Dict[str, Any]:
    rows = []
    for n in radii:
        t0 = time.time()
        sc = build(dim, n, dx, kernel, ratio, sigma, init, dict(physics))
        r = settle(sc, t_min, t_max, verbose=verbose)
        r.update(n=n, radius=n * dx, laplace=(1 if dim == 2 else 2) * sigma / (n * dx), wall_s=time.time() - t0)
        rows.append(r)
        print(f"  {kernel} {dim}D h/dx={ratio} R/dx={n:3d} N={r['n_particles']:6d} t={r['t_end']:.2f} tau "
              f"settled={r['settled']} (|v|max/tol={r['v_over_tol']:.2f}) p_in={r['p_in']:10.2f} Pa "
              f"(+-{r['p_std']:.2f}) k*sigma/R={r['laplace']:.2f} Pa aspect={r['aspect']:.3f} "
              f"[{r['steps']} steps, {r['wall_s']:.0f} s]", flush=True)
    f = analysis.laplace_fit([r["radius"] for r in rows], [r["p_in"] for r in rows], dim)
    h = ratio * dx
    kappa_cur = rows[0]["s_ff"] / mean_field_strength(sigma, dx, h, dim)
    f.update(kappa_current=kappa_cur, sigma=sigma)
    reasons = []
    if not f["sigma_num"] > 0:
        reasons.append("sigma_num <= 0: p_in does not rise with 1/R")
    if not f["r2"] > 0.9:
        reasons.append(f"p_in is not linear in 1/R (R^2 = {f['r2']:.2f})")
    if not all(r["settled"] for r in rows):
        reasons.append("not every drop settled")
    f["kappa"] = kappa_cur * sigma / f["sigma_num"] if f["sigma_num"] > 0 else float("nan")
    f["valid"] = not reasons
    f["reasons"] = reasons
    ef = energy_fit(rows)
    ef["kappa"] = kappa_cur * sigma / ef["gamma"] if ef["gamma"] > 0 else float("nan")
    f["energy"] = ef
    return dict(kernel=kernel, dim=dim, ratio=ratio, dx=dx, init=init, physics=physics, rows=rows, fit=f)


def rust_line(res: Dict[str, Any], route: str = "laplace") -> str:
    f = res["fit"]
    radii = ",".join(str(r["n"]) for r in res["rows"])
    if route == "energy":
        ef = f["energy"]
        line = f"({KERNEL_RUST[res['kernel']]}, {res['dim']}, {res['ratio']}, {ef['kappa']:.4f}),"
        return (f"    {line} // energy route, R/dx = {radii}, dx = {res['dx']:g} m, init {res['init']}: "
                f"gamma/sigma = {ef['gamma'] / f['sigma']:.4f} at kappa = {f['kappa_current']:.4f}")
    where = (f"Laplace slope, R/dx = {radii}, dx = {res['dx']:g} m, init {res['init']}: "
             f"sigma_num/sigma = {f['sigma_num'] / f['sigma']:.4f} at kappa = {f['kappa_current']:.4f}")
    line = f"({KERNEL_RUST[res['kernel']]}, {res['dim']}, {res['ratio']}, {f['kappa']:.4f}),"
    if f["valid"]:
        return f"    {line} // {where}"
    return f"    // NOT USABLE ({'; '.join(f['reasons'])}): {line} // {where}"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--kernel", default="all", choices=("cubic", "wendland", "all"))
    ap.add_argument("--dim", default="2", choices=("2", "3", "all"))
    ap.add_argument("--ratio", type=float, action="append", help="h/dx (repeatable; default 1.3)")
    ap.add_argument("--radii", help="comma-separated R/dx (default 15,25,40 in 2D, 6,8,10 in 3D)")
    ap.add_argument("--dx", type=float, help="particle spacing in m (default 5e-5 in 2D, 1e-4 in 3D)")
    ap.add_argument("--sigma", type=float, default=0.0728, help="surface tension in N/m")
    ap.add_argument("--init", default="rings", choices=("rings", "hex"))
    ap.add_argument("--physics", default="{}", help="JSON of extra Physics options (sensitivity runs)")
    ap.add_argument("--t-min", type=float, default=3.0, help="minimum relaxation, capillary times")
    ap.add_argument("--t-max", type=float, default=8.0, help="maximum relaxation, capillary times")
    ap.add_argument("--json", help="write the raw results here")
    ap.add_argument("-v", "--verbose", action="store_true")
    a = ap.parse_args(argv)
    kernels = ("cubic", "wendland") if a.kernel == "all" else (a.kernel,)
    dims = (2, 3) if a.dim == "all" else (int(a.dim),)
    ratios = a.ratio or [1.3]
    physics = json.loads(a.physics)
    results = []
    for dim in dims:
        radii = tuple(int(x) for x in a.radii.split(",")) if a.radii else DEFAULT_RADII[dim]
        dx = a.dx or DEFAULT_DX[dim]
        for kernel in kernels:
            for ratio in ratios:
                print(f"# {kernel} {dim}D h/dx = {ratio}: static drops R/dx = {radii}, dx = {dx:g} m, "
                      f"sigma = {a.sigma} N/m, init = {a.init}, physics = {physics}", flush=True)
                res = calibrate(kernel, dim, ratio, radii, dx, a.sigma, a.init, physics, a.t_min, a.t_max,
                                a.verbose)
                f = res["fit"]
                print(f"  fit: p_inf = {f['p_inf']:.2f} Pa, sigma_num = {f['sigma_num']:.5f} N/m "
                      f"(sigma_num/sigma = {f['sigma_num'] / a.sigma:.4f}), R^2 = {f['r2']:.3f}, "
                      f"max residual = {f['max_residual']:.2f} Pa, kappa_current = {f['kappa_current']:.4f}",
                      flush=True)
                ef = f["energy"]
                print(f"  energy route: gamma = {ef['gamma']:.5f} N/m (gamma/sigma = {ef['gamma'] / a.sigma:.4f}), "
                      f"e_bulk = {ef['e_bulk']:.4e} J per particle, max residual = {ef['max_rel_residual']:.1%} "
                      f"of gamma S -> kappa_energy = {ef['kappa']:.4f}", flush=True)
                results.append(res)
    print("\n// CALIBRATION table lines (src/physics/surface_tension/iif.rs), Laplace route (docs/theory.md section 7.4):")
    for res in results:
        print(rust_line(res))
    print("// energy route (surface excess of the IIF + EOS energy of the same relaxed drops):")
    for res in results:
        print(rust_line(res, route="energy"))
    if a.json:
        with open(a.json, "w") as fh:
            json.dump(results, fh, indent=1, default=float)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
