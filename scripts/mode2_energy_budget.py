"""Energy budget of the mode-2 drop oscillation under CSF, term by term.

Runs ``scenes.oscillating_drop`` (2D, R = 1 mm, Wendland h = 1.6 dx) with the
kick-drift-kick integrator and, at every step, rebuilds in numpy each force
of the engine's pair loop from the state and the cached rates:

* the Riemann pressure flux, split into its centred part
  P*_c = (Z_j p_i + Z_i p_j)/(Z_i + Z_j) and its limiter (dissipative) part
  P*_d = phi Z_i Z_j (U_L - U_R)/(Z_i + Z_j), and the continuity equation
  split into its centred part 2 (v_i - v_bar) and the density diffusion
  -2 e dp/(Z_i + Z_j) of v*;
* the viscous force (Morris or Monaghan-Cleary);
* the CSF force -2 sigma kappa (n.m) m / rho, from the engine's curvature
  and colour gradient and the smoothed direction m rebuilt as csf.rs does.

The sum is checked against the engine's total acceleration and density
rate (printed as a relative error). With the kick-drift-kick update,
v^{n+1} - v^n = dt (a^n + a^{n+1})/2, so the kinetic energy change of a
step splits exactly into the work of each force,
dt sum_i m_i (a_X^n + a_X^{n+1})/2 . (v^n + v^{n+1})/2.

The elastic energy is the Tait integral E_el = sum_i m_i int p/rho^2 drho.
The surface energy needs no estimate: between two zero crossings of the
deformation q = <x^2> - <y^2> the drop is round at both ends, so its surface
energy is the same, and the change of KE + E_el over such a half period is
the sum of the work of the CSF, the viscous work and the Riemann
dissipation. Each term is given as its share of the amplitude decay rate,
gamma_X = -W_X / (2 E dt_half), E the mean mode energy of the interval
(KE + E_el - E_el(rest)), so the shares sum to the measured decay rate.

It also compares the viscous dissipation with that of Lamb's potential
flow: the velocity is projected on the mode-2 field u = V (x, -y)/R, and
the measured dissipation is set against 4 pi mu V^2 (2 mu int e:e of that
flow) and against the discrete dissipation of the pure mode-2 field on the
current particles.

Usage::

    nice -n 5 python scripts/mode2_energy_budget.py --viscosity-model monaghan_cleary --periods 3
    python scripts/mode2_energy_budget.py --help
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time

import numpy as np
from scipy.spatial import cKDTree

import dropsph
from dropsph import scenes
from dropsph.analysis import fit_damped_cosine

RELIABLE, FULL_WEIGHT = 0.1, 0.3


def wendland2d(r, h):
    """W and (dW/dr)/r of the 2D Wendland C2 kernel (src/numerics/kernel.rs)."""
    alpha = 7.0 / (4.0 * math.pi * h * h)
    q = r / h
    t = np.clip(1.0 - 0.5 * q, 0.0, None)
    w = alpha * t**4 * (2.0 * q + 1.0)
    dw_r = -5.0 * alpha / (h * h) * t**3
    return w, dw_r


def smoothstep(s):
    s = np.clip(s, 0.0, 1.0)
    return s * s * (3.0 - 2.0 * s)


def tait_energy(rho, rho0, c0):
    """Specific elastic energy int_{rho0}^{rho} p/rho'^2 drho' of the Tait EOS (gamma 7)."""
    B = rho0 * c0 * c0 / 7.0
    return B * (rho**6 / (6.0 * rho0**7) + 1.0 / rho - 7.0 / (6.0 * rho0))


class Terms:
    """The engine's fluid forces and density rate rebuilt in numpy, term by term."""

    def __init__(self, sim, model, mu, sigma, eta, limiter):
        self.sim = sim
        self.model = model
        self.mu = mu
        self.sigma = sigma
        self.eta = eta if limiter else None
        self.h = sim.smoothing_length
        self.dx = sim.scene.dx
        self.c0 = sim.sound_speed
        self.rho0 = sim.scene.rest_density
        self.nf = sim.n_fluid

    def state(self):
        s, nf = self.sim, self.nf
        return (np.array(s.positions)[:nf], np.array(s.velocities)[:nf], np.array(s.densities)[:nf],
                np.array(s.pressures)[:nf], np.array(s.masses)[:nf])

    def pairs(self, x):
        tree = cKDTree(x)
        p = tree.query_pairs(2.0 * self.h, output_type="ndarray")
        i = np.concatenate([p[:, 0], p[:, 1]])
        j = np.concatenate([p[:, 1], p[:, 0]])
        return i, j

    def compute(self, v=None):
        """Every term at the current state. ``v``: the velocity the engine's
        last evaluation saw (kick-drift-kick evaluates at v^{n+1/2}, then
        kicks to v^{n+1}), default the current velocity."""
        x, v_now, rho, p, m = self.state()
        v = v_now if v is None else v
        nf, h = self.nf, self.h
        i, j = self.pairs(x)
        xij = x[i] - x[j]
        r2 = (xij**2).sum(1)
        r = np.sqrt(r2)
        e = xij / r[:, None]
        w, dw_r = wendland2d(r, h)
        g = xij * dw_r[:, None]  # grad_i W_ij
        c = self.c0 * (rho / self.rho0) ** 3
        z = rho * c
        zi, zj = z[i], z[j]
        iz = 1.0 / (zi + zj)
        ehat = -e
        uL = (v[i] * ehat).sum(1)
        uR = (v[j] * ehat).sum(1)
        dp = p[i] - p[j]
        if self.eta is None:
            phi = np.ones_like(uL)
        else:
            phi = np.minimum(self.eta * np.maximum(uL - uR, 0.0) / (0.5 * (c[i] + c[j])), 1.0)
        pc = (zj * p[i] + zi * p[j]) * iz
        pd = phi * zi * zj * (uL - uR) * iz
        vbar = (v[i] * zi[:, None] + v[j] * zj[:, None]) * iz[:, None]
        vdiff = ehat * (dp * iz)[:, None]
        mj = m[j]

        def gather(vec):
            out = np.zeros((nf, 2))
            np.add.at(out, i, vec)
            return out

        def gather1(s):
            out = np.zeros(nf)
            np.add.at(out, i, s)
            return out

        rr = 1.0 / (rho[i] * rho[j])
        a_pc = gather(-g * (mj * 2.0 * pc * rr)[:, None])
        a_pd = gather(-g * (mj * 2.0 * pd * rr)[:, None])
        drho_c = gather1(mj * 2.0 * ((v[i] - vbar) * g).sum(1))
        drho_d = gather1(mj * 2.0 * ((-vdiff) * g).sum(1))
        vij = v[i] - v[j]
        mu2 = 2.0 * self.mu
        if self.model == "monaghan_cleary":
            k = 4.0 * mu2 * (vij * xij).sum(1) * rr / (r2 + 0.01 * h * h)
            a_v = gather(g * (mj * k)[:, None])
        else:
            k = mu2 * (xij * g).sum(1) * rr / (r2 + 0.01 * h * h)
            a_v = gather(vij * (mj * k)[:, None])
        a_st = self.csf(x, rho, m, i, j, w)
        return dict(x=x, v=v, rho=rho, p=p, m=m, a_pc=a_pc, a_pd=a_pd, a_v=a_v, a_st=a_st,
                    drho_c=drho_c, drho_d=drho_d, pairs=(i, j, xij, r2, g, rr))

    def csf(self, x, rho, m, i, j, w):
        s = self.sim
        n = np.array(s.surface_normals)
        kappa = np.array(s.curvatures)
        nn = np.linalg.norm(n, axis=1)
        wt = smoothstep((nn * self.h - RELIABLE) / (FULL_WEIGHT - RELIABLE))
        unit_on = nn * self.h > RELIABLE
        safe = np.where(nn > 0, nn, 1.0)
        w0, _ = wendland2d(np.zeros(1), self.h)
        sm = n * (wt * w0[0] * m / (rho * safe))[:, None]
        use = wt[j] > 0
        contrib = n[j] * (w * wt[j] * m[j] / (rho[j] * safe[j]))[:, None]
        np.add.at(sm, i[use], contrib[use])
        smn = np.linalg.norm(sm, axis=1)
        mhat = sm / np.where(smn > 0, smn, 1.0)[:, None]
        a = -mhat * (2.0 * self.sigma * kappa * (n * mhat).sum(1) / rho)[:, None]
        a[~unit_on] = 0.0
        return a


def dissipation(model, mu, h, m, v, pairs):
    """Viscous dissipation -sum_i m_i v_i . a_visc,i of the velocity field v (W/m)."""
    i, j, xij, r2, g, rr = pairs
    vij = v[i] - v[j]
    mu2 = 2.0 * mu
    if model == "monaghan_cleary":
        k = 4.0 * mu2 * (vij * xij).sum(1) * rr / (r2 + 0.01 * h * h)
        pw = (vij * g).sum(1) * k
    else:
        k = mu2 * (xij * g).sum(1) * rr / (r2 + 0.01 * h * h)
        pw = (vij * vij).sum(1) * k
    # the pair sum counts each pair twice; sum_i m_i v_i . a_i = 1/2 sum_ij m_i m_j (...)
    return -0.5 * float((m[i] * m[j] * pw).sum())


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--viscosity-model", default="monaghan_cleary", choices=["morris", "monaghan_cleary"])
    ap.add_argument("--mu", type=float, default=0.01)
    ap.add_argument("--rdx", type=float, default=12.0, help="R/dx")
    ap.add_argument("--c0", type=float, default=None, help="sound speed (default: automatic)")
    ap.add_argument("--periods", type=float, default=3.0)
    ap.add_argument("--cfl", type=float, default=0.25)
    ap.add_argument("--no-limiter", action="store_true")
    ap.add_argument("--integrator", default="kdk", choices=["kdk"],
                    help="only kdk: its rates belong to the end state of each step")
    ap.add_argument("--json", default=None, help="write the per-interval numbers here")
    a = ap.parse_args(argv)

    R, sigma = 1e-3, 0.0728
    over = dict(viscosity_model=a.viscosity_model, integrator=a.integrator, cfl=a.cfl)
    if a.c0 is not None:
        over["sound_speed"] = a.c0
    if a.no_limiter:
        over["riemann_limiter"] = False
    sc = scenes.oscillating_drop(2, R, R / a.rdx, viscosity=a.mu, **over)
    sim = dropsph.Simulation(sc)
    phys = sc.physics
    terms = Terms(sim, a.viscosity_model, a.mu, sigma, phys.limiter_eta, phys.riemann_limiter)
    rho0, c0, h = terms.rho0, terms.c0, terms.h
    T = sc.meta["period"]
    print(f"# n_fluid {sim.n_fluid}, c0 {c0:.3f} m/s, dt {sim.dt:.3e} s, h {h:.3e} m, "
          f"{a.viscosity_model}, mu {a.mu}, limiter {phys.riemann_limiter}, T {T:.4e} s", flush=True)

    names = ["pc", "pd", "v", "st"]
    t_end = a.periods * T
    rows = []
    check = []
    prev = None
    t0 = time.time()
    last_dt = 0.0
    while True:
        acc, drho = (np.array(q) for q in sim._engine.cached_rates()[:2])
        acc, drho = acc[: sim.n_fluid], drho[: sim.n_fluid]
        # the rates of the step's evaluation saw v^{n+1/2} = v^{n+1} - dt/2 a^{n+1}
        # (at t = 0: v^0)
        v_eval = np.array(sim.velocities)[: sim.n_fluid] - 0.5 * last_dt * acc
        f = terms.compute(v_eval)
        f["v"] = np.array(sim.velocities)[: sim.n_fluid]
        a_sum = f["a_pc"] + f["a_pd"] + f["a_v"] + f["a_st"]
        check.append((np.abs(a_sum - acc).max() / np.abs(acc).max(),
                      np.abs(f["drho_c"] + f["drho_d"] - drho).max() / max(np.abs(drho).max(), 1e-30)))
        m, v, rho, x = f["m"], f["v"], f["rho"], f["x"]
        ke = 0.5 * float((m * (v**2).sum(1)).sum())
        eel = float((m * tait_energy(rho, rho0, c0)).sum())
        xc = x - (m[:, None] * x).sum(0) / m.sum()
        q = float((m * (xc[:, 0] ** 2 - xc[:, 1] ** 2)).sum() / m.sum())
        # mode-2 amplitude V (u = V x/R, v = -V y/R) by least squares
        basis = np.stack([xc[:, 0], -xc[:, 1]], 1) / R
        V = float((m * (v * basis).sum(1)).sum() / (m * (basis**2).sum(1)).sum())
        V_eval = float((m * (v_eval * basis).sum(1)).sum() / (m * (basis**2).sum(1)).sum())
        d_meas = dissipation(a.viscosity_model, a.mu, h, m, v, f["pairs"])
        d_mode = dissipation(a.viscosity_model, a.mu, h, m, V * basis, f["pairs"])
        d_lamb = 4.0 * math.pi * a.mu * V * V
        ke_mode = 0.5 * float((m * ((V * basis) ** 2).sum(1)).sum())
        # elastic rates of the two continuity parts (continuous time)
        prho = f["p"] / rho**2
        rec = dict(t=sim.time, dt_next=sim.dt, ke=ke, eel=eel, q=q, V=V, ke_mode=ke_mode,
                   d_meas=d_meas, d_mode=d_mode, d_lamb=d_lamb,
                   el_c=float((m * prho * f["drho_c"]).sum()), el_d=float((m * prho * f["drho_d"]).sum()))
        # continuous-time power of each force at this state (with the velocity of the evaluation)
        for k in names:
            rec["p_" + k] = float((m * (f["a_" + k] * v_eval).sum(1)).sum())
            # the generalised force on the mode coordinate V and its power V F
            rec["pm_" + k] = V_eval * float((m * (f["a_" + k] * basis).sum(1)).sum())
        if prev is not None:
            dt = sim.time - prev["t"]
            vbar = 0.5 * (v + prev["vel"])
            for k in names:
                abar = 0.5 * (f["a_" + k] + prev["a_" + k])
                rec["w_" + k] = dt * float((m * (abar * vbar).sum(1)).sum())
            rec["dke"] = ke - prev["ke"]
            # the density update of this step: rho^{n+1} = rho^n + dt drho^n (drho of the
            # previous evaluation), so the elastic change splits exactly with the secant
            # slope (e(rho1) - e(rho0)) / (rho1 - rho0) of each particle
            r0 = prev["rho"]
            de = tait_energy(rho, rho0, c0) - tait_energy(r0, rho0, c0)
            drr = rho - r0
            slope = np.where(np.abs(drr) > 1e-9 * rho0, de / np.where(drr == 0, 1.0, drr), prho)
            rec["wel_c"] = dt * float((m * slope * prev["drho_c"]).sum())
            rec["wel_d"] = dt * float((m * slope * prev["drho_d"]).sum())
            rec["deel"] = eel - prev["eel"]
        rows.append(rec)
        prev = dict(t=sim.time, vel=v, ke=ke, eel=eel, rho=rho, drho_c=f["drho_c"], drho_d=f["drho_d"],
                    **{"a_" + k: f["a_" + k] for k in names})
        if sim.time >= t_end:
            break
        t_before = sim.time
        sim.step(1)
        last_dt = sim.time - t_before
    wall = time.time() - t0
    err_a = max(c[0] for c in check)
    err_r = max(c[1] for c in check)
    print(f"# {len(rows) - 1} steps in {wall:.0f} s; numpy rebuild vs engine: max |a| error {err_a:.2e}, "
          f"max |drho| error {err_r:.2e} (relative to the largest)", flush=True)

    t = np.array([r["t"] for r in rows])
    qs = np.array([r["q"] for r in rows])
    ke = np.array([r["ke"] for r in rows])
    eel = np.array([r["eel"] for r in rows])

    def steps(key):
        return np.array([0.0] + [r[key] for r in rows[1:]])

    def trapz(key):
        y = np.array([r[key] for r in rows])
        return np.concatenate([[0.0], 0.5 * (y[1:] + y[:-1]) * np.diff(t)])

    disc = {k: steps("w_" + k) for k in names}
    disc["elc"], disc["eld"] = steps("wel_c"), steps("wel_d")
    resid_ke = steps("dke") - sum(disc[k] for k in names)
    resid_el = steps("deel") - disc["elc"] - disc["eld"]
    print(f"# split checks: max |dKE - sum W| per step {np.abs(resid_ke).max():.2e} J/m, "
          f"max |dE_el - sum W_el| {np.abs(resid_el).max():.2e} J/m (KE up to {ke.max():.2e} J/m)")
    cont = {k: trapz("p_" + k) for k in names}
    cont["elc"], cont["eld"] = trapz("el_c"), trapz("el_d")
    # dissipation (positive) of: the actual field, the pure mode-2 field on the
    # particles, Lamb's potential flow of the same amplitude
    diss = {k: trapz(k) for k in ("d_meas", "d_mode", "d_lamb")}
    modep = {k: trapz("pm_" + k) for k in names}
    ke_mode = np.array([r["ke_mode"] for r in rows])

    # samples for the fitted decay (as the test: every T/40)
    ts = np.arange(0, t_end + 1e-12, T / 40)
    idx = np.unique(np.minimum(np.searchsorted(t, ts - 1e-15), len(t) - 1))
    fw, fg, fA, fphi, fc, frms = fit_damped_cosine(t[idx], qs[idx], sc.meta["omega"], sc.meta["decay_rate"])
    print(f"# fit of q: omega {fw:.1f} rad/s (theory {sc.meta['omega']:.1f}), decay {fg:.2f} 1/s "
          f"(theory {sc.meta['decay_rate']:.1f}), rms/A {frms / abs(fA):.3f}")

    # zero crossings of q - c (c the fitted offset): the drop is round at both ends
    sg = np.sign(qs - fc)
    zc = np.where(sg[1:] * sg[:-1] < 0)[0] + 1
    zc = [k if abs(qs[k] - fc) < abs(qs[k - 1] - fc) else k - 1 for k in zc]
    keep = [0]
    for k in zc:  # t = 0 is round too; skip crossings closer than T/8 (noise about c)
        if t[k] - t[keep[-1]] > T / 8:
            keep.append(k)
    zc = keep
    # elastic energy of the round drop at rest: E_el at the crossings oscillates about it;
    # take the mean over the run
    e_rest = float(eel.mean())
    cols = [("gamma", "total: -dE/(2 E dt)"),
            ("st", "CSF work"), ("visc", "viscous work"), ("centred", "Riemann centred P* + continuity"),
            ("limiter", "Riemann limiter P*_d"), ("diffusion", "Riemann density diffusion"),
            ("st_c", "CSF, continuous time"), ("visc_c", "viscous, continuous"),
            ("centred_c", "centred, continuous"), ("limiter_c", "limiter, continuous"),
            ("diffusion_c", "diffusion, continuous"),
            ("st_mode", "CSF, its mode-2 part V F_mode"), ("visc_mode", "viscous, mode-2 part"),
            ("press_mode", "Riemann pressure (P*_c + P*_d), mode-2 part"),
            ("lamb", "Lamb: 4 pi mu V^2"), ("modevisc", "SPH viscous of the pure mode field")]
    print("# shares of the amplitude decay rate, gamma_X = -W_X / (2 E dt) in 1/s, per half period")
    print("# between zero crossings of q; the discrete terms st + visc + centred + limiter + diffusion")
    print("# sum to gamma exactly; *_c: the same terms from the continuous-time powers")
    for key, what in cols:
        print(f"#   {key:>11}: {what}")
    print(f"{'t0/T':>6} {'t1/T':>6} {'E (J/m)':>9} {'KEmode':>6} " + " ".join(f"{k:>9}" for k, _ in cols))
    out = []
    for k0, k1 in zip(zc[:-1], zc[1:]):
        dt_i = t[k1] - t[k0]
        E0 = ke[k0] + eel[k0] - e_rest
        E1 = ke[k1] + eel[k1] - e_rest
        E = 0.5 * (E0 + E1)

        def g(series):
            return float(-series[k0 + 1:k1 + 1].sum() / (2.0 * E * dt_i))

        row = dict(t0=t[k0] / T, t1=t[k1] / T, E=E,
                   ke_mode_share=float(ke_mode[k0:k1 + 1].mean() / ke[k0:k1 + 1].mean()),
                   gamma=-(E1 - E0) / (2.0 * E * dt_i),
                   st=g(disc["st"]), visc=g(disc["v"]), centred=g(disc["pc"] + disc["elc"]),
                   limiter=g(disc["pd"]), diffusion=g(disc["eld"]),
                   st_c=g(cont["st"]), visc_c=g(cont["v"]), centred_c=g(cont["pc"] + cont["elc"]),
                   limiter_c=g(cont["pd"]), diffusion_c=g(cont["eld"]),
                   st_mode=g(modep["st"]), visc_mode=g(modep["v"]), press_mode=g(modep["pc"] + modep["pd"]),
                   lamb=-g(diss["d_lamb"]), modevisc=-g(diss["d_mode"]), visc_pairs=-g(diss["d_meas"]))
        out.append(row)
        print(f"{row['t0']:6.3f} {row['t1']:6.3f} {E:9.3e} {row['ke_mode_share']:6.3f} "
              + " ".join(f"{row[k]:9.2f}" for k, _ in cols))
    later = out[1:] if len(out) > 1 else out
    mean = {k: float(np.mean([r[k] for r in later])) for k in later[0]}
    print(f"{'mean':>6} {'':>6} {mean['E']:9.3e} {mean['ke_mode_share']:6.3f} "
          + " ".join(f"{mean[k]:9.2f}" for k, _ in cols) + "   (without the first half period)")
    print(f"# viscous dissipation of the pair sum at each state: {mean['visc_pairs']:.2f} 1/s "
          f"(continuous viscous work: {mean['visc_c']:.2f})")
    if a.json:
        with open(a.json, "w") as fh:
            json.dump(dict(args=vars(a), c0=c0, n_fluid=sim.n_fluid,
                           fit=dict(omega=fw, decay=fg, rms_over_A=frms / abs(fA)),
                           intervals=out, mean_after_first=mean), fh, indent=1)
    return out

if __name__ == "__main__":
    sys.exit(0 if main() is not None else 1)
