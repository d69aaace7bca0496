"""Why the CSF force does net work on the mode-2 oscillation: its curl.

A force that depends on the positions only, F(x), does work over a closed
path that equals the path integral of its curl: along a path that retraces
itself (every particle moving back and forth in phase) the work is zero,
whether F is a gradient or not. Over one oscillation period with small
displacements xi_a(t) = Re(xi^_a e^{i w t}) about a mean configuration x_bar,

    W_cycle = pi sum_ab J_ab Im(xi^_b conj(xi^_a)),   J_ab = dF_a/dx_b at x_bar,

to which only the antisymmetric part of the Jacobian J contributes (a
gradient has a symmetric J and gives zero). This script

1. runs ``scenes.oscillating_drop`` (2D, R/dx = 12, kick-drift-kick) to the
   window [t0, t0 + T_meas] between two zero crossings of q a period apart;
2. measures the work of the CSF force over that period (the force rebuilt
   in numpy from positions and densities exactly as csf.rs computes it,
   checked against the engine's curvatures);
3. takes the Fourier amplitude of each particle's displacement at the
   measured frequency, the Jacobian of the CSF force (central differences)
   at the mean configuration, and the predicted W_cycle;
4. splits the prediction by the particles' rows (the last row, the second
   row, inside) and by the phase of the tangential against the normal
   motion.

Usage::

    nice -n 5 python scripts/mode2_csf_curl.py [--mu 0.01] [--viscosity-model monaghan_cleary]
"""

from __future__ import annotations

import argparse
import math

import numpy as np
from scipy.spatial import cKDTree

import dropsph
from dropsph import scenes

RELIABLE, FULL_WEIGHT = 0.1, 0.3


def wendland2d(r, h):
    alpha = 7.0 / (4.0 * math.pi * h * h)
    q = r / h
    t = np.clip(1.0 - 0.5 * q, 0.0, None)
    return alpha * t**4 * (2.0 * q + 1.0), -5.0 * alpha / (h * h) * t**3


def smoothstep(s):
    s = np.clip(s, 0.0, 1.0)
    return s * s * (3.0 - 2.0 * s)


def csf_force(x, rho, m, h, dx, sigma, pairs=None, frozen=None):
    """Colour gradient, curvature kappa_s and CSF acceleration of csf.rs (2D, no walls).

    ``frozen``: a dict that may hold ``kappa`` (curvature), ``delta`` (n.m)
    and ``dir`` (m^) arrays; each given factor of
    a = -2 sigma kappa (n.m) m^ / rho is taken from it instead of from x, so
    the Jacobian of the force splits into the parts of the three factors
    (product rule). The dict gets the three factors of this call as
    ``out_kappa``, ``out_delta``, ``out_dir``."""
    nf = len(x)
    if pairs is None:
        p = cKDTree(x).query_pairs(2.0 * h * 1.05, output_type="ndarray")
        pairs = (np.concatenate([p[:, 0], p[:, 1]]), np.concatenate([p[:, 1], p[:, 0]]))
    i, j = pairs
    xij = x[i] - x[j]
    r2 = (xij**2).sum(1)
    r = np.sqrt(r2)
    w, dw_r = wendland2d(r, h)
    inside = r < 2.0 * h
    w, dw_r = w * inside, dw_r * inside
    V = m / rho
    n = np.zeros((nf, 2))
    np.add.at(n, i, -xij * (dw_r * V[j])[:, None])
    nn = np.linalg.norm(n, axis=1)
    wt = smoothstep((nn * h - RELIABLE) / (FULL_WEIGHT - RELIABLE))
    on = nn * h > RELIABLE
    u = np.where(on[:, None], n / np.where(nn > 0, nn, 1.0)[:, None], 0.0)
    vj = wt[j] * V[j]
    cos = (xij * u[i]).sum(1)
    num = np.zeros(nf)
    den = np.zeros(nf)
    np.add.at(num, i, ((u[j] - u[i]) * xij).sum(1) * dw_r * vj)
    np.add.at(den, i, -(r2 - cos * cos) * dw_r * vj)
    kmax = 1.0 / h
    kh = np.where(den > 0, np.clip(num / np.where(den > 0, den, 1.0), -kmax, kmax), 0.0)
    kappa = np.where(on, kh / (1.0 + kh * 0.5 * dx), 0.0)
    w0 = wendland2d(np.zeros(1), h)[0][0]
    safe = np.where(nn > 0, nn, 1.0)
    sm = n * (wt * w0 * V / safe)[:, None]
    np.add.at(sm, i, n[j] * (w * vj / safe[j])[:, None])
    smn = np.linalg.norm(sm, axis=1)
    mh = sm / np.where(smn > 0, smn, 1.0)[:, None]
    delta = (n * mh).sum(1)
    if frozen is not None:
        frozen["out_kappa"], frozen["out_delta"], frozen["out_dir"] = kappa, delta, mh
        kappa = frozen.get("kappa", kappa)
        delta = frozen.get("delta", delta)
        mh = frozen.get("dir", mh)
    a = -mh * (2.0 * sigma * kappa * delta / rho)[:, None]
    a[~on] = 0.0
    return n, kappa, a, pairs


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--viscosity-model", default="monaghan_cleary", choices=["morris", "monaghan_cleary"])
    ap.add_argument("--mu", type=float, default=0.01)
    ap.add_argument("--c0", type=float, default=None)
    ap.add_argument("--formulation", default="riemann", choices=["riemann", "classic"])
    ap.add_argument("--start", type=float, default=1.0, help="start looking for the window at this many T")
    a = ap.parse_args(argv)
    R, sigma = 1e-3, 0.0728
    over = dict(viscosity_model=a.viscosity_model, integrator="kdk", formulation=a.formulation)
    if a.c0 is not None:
        over["sound_speed"] = a.c0
    sc = scenes.oscillating_drop(2, R, R / 12, viscosity=a.mu, **over)
    sim = dropsph.Simulation(sc)
    nf, h, dx, T = sim.n_fluid, sim.smoothing_length, sc.dx, sc.meta["period"]
    m = np.array(sim.masses)[:nf]

    def q_of(x):
        xc = x - (m[:, None] * x).sum(0) / m.sum()
        return float((m * (xc[:, 0] ** 2 - xc[:, 1] ** 2)).sum() / m.sum())

    sim.run(a.start * T)
    # the window: from an upward zero crossing of q to the next one (one period)
    xs, rhos, vs, ts = [], [], [], []
    q_prev = q_of(np.array(sim.positions)[:nf])
    started, done, kappa_err = False, False, 0.0
    while not done:
        sim.step(1)
        x = np.array(sim.positions)[:nf]
        q = q_of(x)
        if q_prev < 0 <= q:
            if started and sim.time - ts[0] > 0.5 * T:
                done = True
            started = True
        if started:
            xs.append(x)
            rhos.append(np.array(sim.densities)[:nf])
            vs.append(np.array(sim.velocities)[:nf])
            ts.append(sim.time)
        q_prev = q
    X, RHO, VV, t = np.array(xs), np.array(rhos), np.array(vs), np.array(ts)
    # CSF work over the window (trapezoid of the force over each step times the displacement;
    # the kick-drift-kick drift is x^{n+1} - x^n = dt v^{n+1/2})
    A = []
    for k in range(len(t)):
        n, kap, acc, _ = csf_force(X[k], RHO[k], m, h, dx, sigma)
        A.append(acc)
        if k == len(t) - 1:
            kappa_err = float(np.abs(kap - np.array(sim.curvatures)).max() * R)
    A = np.array(A)
    dX = np.diff(X, axis=0)
    W_meas = float((m[None, :, None] * 0.5 * (A[1:] + A[:-1]) * dX).sum())
    ke = 0.5 * (m[None, :] * (VV**2).sum(2)).sum(1)
    E = float(ke.mean()) * 2.0  # the mode energy: twice the mean kinetic energy over a period
    Tm = t[-1] - t[0]
    print(f"# window {t[0] / T:.3f}-{t[-1] / T:.3f} T ({len(t)} states), curvature check |kappa - engine| R "
          f"{kappa_err:.1e}")
    print(f"# CSF work over the period: {W_meas:.3e} J/m, as a decay-rate share -W/(2 E T) = "
          f"{-W_meas / (2 * E * Tm):.2f} 1/s")

    # Fourier amplitude of the displacements at the window's frequency
    omega = 2.0 * math.pi / Tm
    wts = np.gradient(t)
    wts[0] *= 0.5
    wts[-1] *= 0.5  # trapezoid weights on the closed period
    ph = np.exp(-1j * omega * (t - t[0]))
    Xbar = (X * wts[:, None, None]).sum(0) / wts.sum()
    xi = ((X - Xbar) * (wts * ph)[:, None, None]).sum(0) * 2.0 / wts.sum()  # complex amplitude (nf, 2)
    rhobar = (RHO * wts[:, None]).sum(0) / wts.sum()
    rhohat = ((RHO - rhobar) * (wts * ph)[:, None]).sum(0) * 2.0 / wts.sum()

    # Jacobian of the force m_i a_i at the mean configuration, by central differences
    eps = 1e-4 * dx
    base = csf_force(Xbar, rhobar, m, h, dx, sigma)
    pairs = base[3]
    f0 = {}
    csf_force(Xbar, rhobar, m, h, dx, sigma, pairs, f0)
    factors = {"kappa": f0["out_kappa"], "delta": f0["out_delta"], "dir": f0["out_dir"]}
    # the full Jacobian and the part of each factor (the other two frozen)
    parts = {"all": None, "kappa": ("delta", "dir"), "delta": ("kappa", "dir"), "dir": ("kappa", "delta")}
    Js = {k: np.zeros((2 * nf, 2 * nf)) for k in parts}
    for b in range(2 * nf):
        xp, xm = Xbar.copy(), Xbar.copy()
        xp[b // 2, b % 2] += eps
        xm[b // 2, b % 2] -= eps
        for k, fz in parts.items():
            fr = None if fz is None else {q: factors[q] for q in fz}
            fp = csf_force(xp, rhobar, m, h, dx, sigma, pairs, None if fr is None else dict(fr))[2] * m[:, None]
            fm = csf_force(xm, rhobar, m, h, dx, sigma, pairs, None if fr is None else dict(fr))[2] * m[:, None]
            Js[k][:, b] = ((fp - fm) / (2 * eps)).ravel()
    J = Js["all"]
    # and with respect to the densities (V_j = m_j / rho_j and 1/rho_i)
    Jr = np.zeros((2 * nf, nf))
    er = 1e-6 * 1000.0
    for b in range(nf):
        rp, rm = rhobar.copy(), rhobar.copy()
        rp[b] += er
        rm[b] -= er
        fp = csf_force(Xbar, rp, m, h, dx, sigma, pairs)[2] * m[:, None]
        fm = csf_force(Xbar, rm, m, h, dx, sigma, pairs)[2] * m[:, None]
        Jr[:, b] = ((fp - fm) / (2 * er)).ravel()
    z = xi.ravel()
    JA = 0.5 * (J - J.T)
    asym = np.linalg.norm(JA) / np.linalg.norm(J)
    # W = sum_ab J_ab oint xi_b dxi_a = pi sum_ab J_ab Im(xi_b conj(xi_a))
    Wmat = math.pi * J * np.imag(np.outer(np.conj(z), z))
    W_pos = float(Wmat.sum())
    W_rho = float(math.pi * (Jr * np.imag(np.outer(np.conj(z), rhohat))).sum())
    print(f"# Jacobian: |J_antisym| / |J| = {asym:.3f}")
    Wz = np.imag(np.outer(np.conj(z), z))
    for k in ("kappa", "delta", "dir"):
        Wk = float(math.pi * (Js[k] * Wz).sum())
        print(f"#   part of the factor {k:>5} (the others frozen): W = {Wk:.3e} J/m ({-Wk / (2 * E * Tm):.2f} 1/s)")
    print(f"# predicted from the phases of the displacements: W_pos = {W_pos:.3e} J/m "
          f"({-W_pos / (2 * E * Tm):.2f} 1/s); of the densities: W_rho = {W_rho:.3e} J/m "
          f"({-W_rho / (2 * E * Tm):.2f} 1/s); measured {W_meas:.3e}")

    # by row: the force on particle a (the row sum of Wmat over b)
    nn = np.linalg.norm(base[0], axis=1) * h
    rows = {"last row (|n|h > 0.3)": nn > 0.3, "second row (0.1-0.3)": (nn > 0.1) & (nn <= 0.3),
            "inside (|n|h <= 0.1)": nn <= 0.1}
    per_a = Wmat.sum(1).reshape(nf, 2).sum(1)
    per_b = Wmat.sum(0).reshape(nf, 2).sum(1)
    for name, sel in rows.items():
        print(f"#   {name:>24}: {sel.sum():4d} particles, work of the force on them "
              f"{-per_a[sel].sum() / (2 * E * Tm):7.2f} 1/s, through their own motion "
              f"{-per_b[sel].sum() / (2 * E * Tm):7.2f} 1/s")
    # tangential against normal phase of the surface particles
    c = Xbar - (m[:, None] * Xbar).sum(0) / m.sum()
    er_ = c / np.linalg.norm(c, axis=1)[:, None]
    et_ = np.stack([-er_[:, 1], er_[:, 0]], 1)
    xr = (xi * er_).sum(1)
    xt = (xi * et_).sum(1)
    sel = nn > 0.3
    dphi = np.angle(xt[sel] * np.conj(xr[sel]) * np.sign(np.real(xt[sel] * np.conj(xr[sel]))))
    print(f"# last row: |xi_t|/|xi_r| = {np.median(np.abs(xt[sel]) / np.abs(xr[sel])):.2f} (median); "
          f"phase of xi_t against +-xi_r: median {np.degrees(np.median(dphi)):.2f} deg, "
          f"mean |.| {np.degrees(np.mean(np.abs(dphi))):.2f} deg")
    # the mode-2 (radial) motion of the rows: phase of the last row's radial motion against
    # the interior's
    th = np.arctan2(c[:, 1], c[:, 0])
    r_ = np.linalg.norm(c, axis=1)
    for name, s in rows.items():
        amp = (xr[s] * np.cos(2 * th[s])).mean()
        print(f"#   {name:>24}: radial mode-2 amplitude {abs(amp) / dx:.3f} dx, phase "
              f"{np.degrees(np.angle(amp)):.2f} deg; mean radius {r_[s].mean() / R:.3f} R")


if __name__ == "__main__":
    main()
