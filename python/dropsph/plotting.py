"""Figures of the drop-impact study (the paper's Figs. 5-7).

Every function builds a :class:`matplotlib.figure.Figure` without pyplot
(so no global state and no display: it renders with the Agg canvas), saves
it if ``path`` is given, and returns it.
"""

from __future__ import annotations

import math
from typing import Any, Optional, Sequence

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from . import analysis

_COLOURS = ("tab:blue", "tab:red", "tab:green", "tab:purple", "tab:orange", "tab:brown", "tab:olive", "tab:cyan")


def _figure(width: float, height: float) -> Figure:
    fig = Figure(figsize=(width, height), layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def _save(fig: Figure, path: Optional[str]) -> Figure:
    if path is not None:
        fig.savefig(path, dpi=130)
    return fig


def _label(r: Any) -> str:
    return f"We = {r.we:g} ({r.dim}D, D/dx = {r.resolution})"


def plot_spread_factor(results: Sequence[Any], path: Optional[str] = None) -> Figure:
    """D*(t*) of each run against Rioboo's 2.8 t*^0.5 (paper Fig. 7): linear
    axes over the whole run, and log-log axes for the early kinematic phase
    with the comparison window shaded.

    Parameters
    ----------
    results : sequence of ImpactResult
        The runs.
    path : str, optional
        Save the figure there (PNG); None only returns it.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig = _figure(11, 4.2)
    ax_lin, ax_log = fig.subplots(1, 2)
    t_max = max((float(r.t_star[-1]) for r in results if len(r.t_star)), default=1.0)
    tt = np.linspace(0, t_max, 400)
    for ax in (ax_lin, ax_log):
        for i, r in enumerate(results):
            c = _COLOURS[i % len(_COLOURS)]
            ax.plot(r.t_star, r.d_star, color=c, lw=1.6, label=_label(r))
            if ax is ax_log and 1.0 in r.spread and 2.0 in r.spread:
                ax.fill_between(r.t_star, r.spread[1.0], r.spread[2.0], color=c, alpha=0.15, lw=0)
    ax_lin.plot(tt, analysis.rioboo(tt), "k--", lw=1.2, label=r"Rioboo 2002: $2.8\,t^{*1/2}$")
    ax_lin.plot(tt, 2 * np.sqrt(tt), "k:", lw=1.0, label=r"geometric $2\,t^{*1/2}$")
    ax_lin.set_xlim(0, t_max)
    ax_lin.set_ylim(bottom=0)
    ax_lin.set_xlabel(r"$t^* = (t - t_{imp})\,U/D$")
    ax_lin.set_ylabel(r"spread factor $D^* = D_c/D$")
    ax_lin.legend(fontsize=8, loc="lower right")
    ax_lin.grid(alpha=0.3)
    lo = 0.01
    te = np.geomspace(lo, max(t_max, 2 * lo), 200)
    ax_log.plot(te, analysis.rioboo(te), "k--", lw=1.2)
    ax_log.plot(te, 2 * np.sqrt(te), "k:", lw=1.0)
    ax_log.axvspan(*analysis.RIOBOO_WINDOW, color="0.85", zorder=0, label="comparison window")
    ax_log.set_xscale("log")
    ax_log.set_yscale("log")
    ax_log.set_xlim(lo, max(t_max, 2 * lo))
    ax_log.set_xlabel(r"$t^*$")
    ax_log.set_ylabel(r"$D^*$ (band 1.0-2.0 dx shaded)")
    ax_log.grid(alpha=0.3, which="both")
    ax_log.legend(fontsize=8, loc="lower right")
    fig.suptitle("Spread factor (cf. paper Fig. 7)")
    return _save(fig, path)


def plot_pressure_probes(results: Sequence[Any], path: Optional[str] = None, zoom_ms: float = 0.4,
                         relative: bool = False) -> Figure:
    """Monitor pressures P1 (drop centre; the Lagrangian P1L dotted), P2
    (contact point) and P3 (wall below it) against time in ms from contact
    (paper Fig. 6), one row per run: the whole run on the left, the first
    ``zoom_ms`` (the acoustic phase) on the right. Gaps are NaN samples (no
    fluid at the monitor).

    Parameters
    ----------
    results : sequence of ImpactResult
        The runs.
    path : str, optional
        Save the figure there (PNG); None only returns it.
    zoom_ms : float
        Length of the zoomed window in ms from contact.
    relative : bool
        Subtract p_ref (the relaxed drop's interior pressure, Pa).

    Returns
    -------
    matplotlib.figure.Figure
    """
    n = max(len(results), 1)
    fig = _figure(12, 2.6 * n + 0.6)
    axes = fig.subplots(n, 2, squeeze=False, width_ratios=[2, 1])
    styles = dict(p1=("tab:blue", "-", "P1 drop centre (Eulerian)"),
                  p1L=("tab:blue", ":", "P1L drop centre (Lagrangian)"),
                  p2=("tab:red", "-", "P2 contact point"), p3=("tab:green", "-", "P3 wall below P2"))
    for row, r in zip(axes, results):
        t = r.t_ms
        for ax, hi in ((row[0], float(t[-1]) if len(t) else 1.0), (row[1], zoom_ms)):
            for k in ("p2", "p3", "p1", "p1L"):
                if k not in r.pressures:
                    continue
                c, ls, lab = styles[k]
                v = r.pressures[k] - (r.p_ref if relative else 0.0)
                ax.plot(t, v / 1e3, color=c, ls=ls, lw=1.0 if k != "p1L" else 0.9, label=lab)
            ax.axhline(r.rest_density * r.sound_speed * r.speed / 1e3, color="0.5", ls="--", lw=0.8,
                       label=r"$\rho_0 c_0 U$")
            ax.axhline(r.rest_density * r.speed**2 / 1e3, color="0.5", ls="-.", lw=0.8, label=r"$\rho U^2$")
            ax.axvline(0.0, color="k", lw=0.6)
            ax.grid(alpha=0.3)
            lo = max(float(t[0]), -0.05) if len(t) else 0.0
            ax.set_xlim(lo, max(hi, lo + 1e-3))
        row[0].set_title(_label(r), fontsize=10)
        row[1].set_title(f"first {zoom_ms:g} ms", fontsize=10)
        row[0].set_ylabel("p - p_ref (kPa)" if relative else "p (kPa)")
    axes[-1, 0].set_xlabel("time from contact (ms)")
    axes[-1, 1].set_xlabel("time from contact (ms)")
    axes[0, 0].legend(fontsize=8, ncol=3, loc="upper right")
    fig.suptitle("Pressure monitors (cf. paper Fig. 6)")
    return _save(fig, path)


def plot_snapshots(results: Sequence[Any], path: Optional[str] = None, max_rows: int = 6) -> Figure:
    """Fluid particles coloured by pressure at several t* (paper Fig. 5): one
    column per run, one row per t*, each row scaled to the drop's extent at
    that time; the wall particles in grey. 3D runs show the slice ``|y| < 2 dx``
    (x-z plane). Axes in units of D.

    Parameters
    ----------
    results : sequence of ImpactResult
        The runs (their recorded snapshots).
    path : str, optional
        Save the figure there (PNG); None only returns it.
    max_rows : int
        At most this many snapshot times.

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.cm as cm
    from matplotlib.colors import Normalize

    runs = [r for r in results if r.snapshots]
    n_cols = max(len(runs), 1)
    n_rows = max((min(len(r.snapshots), max_rows) for r in runs), default=1)
    # per row: half-width and top (in D) over the runs, for a common scale
    halves, tops = [], []
    for i in range(n_rows):
        hs, ts = [0.6], [0.5]
        for r in runs:
            if i < len(r.snapshots):
                x = r.snapshots[i]["positions"]
                hs.append((float(np.max(np.abs(x[:, 0]))) + 3 * r.dx) / r.diameter)
                ts.append((float(np.max(x[:, -1])) + 3 * r.dx) / r.diameter)
        halves.append(max(hs))
        tops.append(max(ts))
    bottom = -0.12
    ratios = [(t - bottom) / (2 * h) for t, h in zip(tops, halves)]
    col_w = 3.6
    fig = _figure(col_w * n_cols + 1.0, sum(col_w * q + 0.3 for q in ratios) + 0.6)
    axes = fig.subplots(n_rows, n_cols, squeeze=False, gridspec_kw=dict(height_ratios=ratios))
    all_p = [s["pressures"] for r in runs for s in r.snapshots[:max_rows]]
    all_p = np.concatenate(all_p) if all_p else np.zeros(1)
    lo, hi = np.percentile(all_p, [1, 99]) if all_p.size else (0.0, 1.0)
    if not (hi > lo):
        hi = lo + 1.0
    norm = Normalize(vmin=lo / 1e3, vmax=hi / 1e3)
    for j, r in enumerate(runs):
        for i in range(n_rows):
            ax = axes[i, j]
            ax.set_yticks([])
            if i >= len(r.snapshots):
                ax.set_visible(False)
                continue
            s = r.snapshots[i]
            x = s["positions"] / r.diameter
            sel = np.ones(len(x), dtype=bool) if r.dim == 2 else np.abs(x[:, 1]) < 2 * r.dx / r.diameter
            w = r.wall_positions / r.diameter
            wsel = np.abs(w[:, 0]) <= halves[i]
            if r.dim == 3:
                wsel &= np.abs(w[:, 1]) < 2 * r.dx / r.diameter
            # marker area ~ a particle's footprint on this panel
            pts_per_d = 72 * col_w / (2 * halves[i])
            size = max(0.2, 0.45 * (pts_per_d * r.dx / r.diameter) ** 2)
            ax.scatter(w[wsel, 0], w[wsel, -1], s=size, c="0.65", lw=0)
            ax.scatter(x[sel, 0], x[sel, -1], s=size, c=s["pressures"][sel] / 1e3, cmap="viridis", norm=norm, lw=0)
            ax.set_xlim(-halves[i], halves[i])
            ax.set_ylim(bottom, tops[i])
            ax.set_aspect("equal")
            ax.text(0.01, 0.95, f"t* = {s['t_star']:.2f}", transform=ax.transAxes, va="top", fontsize=8)
            if i == 0:
                ax.set_title(_label(r), fontsize=10)
    fig.colorbar(cm.ScalarMappable(norm=norm, cmap="viridis"), ax=axes, shrink=0.6, label="pressure (kPa)")
    axes[-1, 0].set_xlabel("x / D")
    fig.suptitle("Drop shape and pressure (cf. paper Fig. 5)")
    return _save(fig, path)


def plot_beta_max(we: Sequence[float], beta_max: Sequence[float], path: Optional[str] = None,
                  label: str = "SPH", dim: int = 2) -> Figure:
    """beta_max against We with the 3D correlations of docs/theory.md §10.1
    (Clanet 0.9 We^0.25, Laan et al. 2014, Pasandideh-Fard, theta = 90 deg).

    Parameters
    ----------
    we : sequence of float
        Weber numbers.
    beta_max : sequence of float
        Maximum spread factors (dimensionless).
    path : str, optional
        Save the figure there (PNG); None only returns it.
    label : str
        Legend label of the points.
    dim : int
        2 or 3 (shown in the title).

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig = _figure(6, 4.2)
    ax = fig.subplots()
    w = np.geomspace(max(min(we) * 0.8, 1.0), max(we) * 1.25, 100)
    corr = [analysis.beta_max_correlations(x) for x in w]
    for key, lab, ls in (("clanet", r"Clanet 2004: $0.9\,We^{1/4}$", "--"), ("laan", "Laan et al. 2014", "-."),
                         ("pasandideh_fard", r"Pasandideh-Fard 1996 ($\theta$ = 90$^\circ$)", ":")):
        ax.plot(w, [c[key] for c in corr], "k", ls=ls, lw=1.0, label=lab + " (3D)")
    ax.plot(we, beta_max, "o-", color="tab:red", label=f"{label} ({dim}D)")
    ax.set_xscale("log")
    ax.set_xlabel("We")
    ax.set_ylabel(r"$\beta_{max} = \max D^*$")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    if any(not math.isfinite(b) for b in beta_max):
        ax.set_title("(some runs had no contact)")
    return _save(fig, path)


_REGIME_MARKERS = dict(deposition=("s", "tab:grey"), recoil=("o", "tab:blue"), rebound=("^", "tab:green"),
                       splash=("*", "tab:red"))


def plot_impact_map(frame: Any, path: Optional[str] = None) -> Figure:
    """The impact map (:func:`dropsph.impact_map.impact_map`) against the
    references: (a) beta_max against We per liquid on the wettest wall, with
    the 3D correlations of Laan et al. 2014 (per liquid, dashed),
    Pasandideh-Fard et al. 1996 (per liquid, dotted) and Clanet et al. 2004; (b) the regime of every case in the (We, contact angle)
    plane, one panel column per liquid, with Mundo et al. 1995's splash
    onset K = 57.7 (a dry smooth wall in air: the ambient gas that sets the
    threshold in reality is not modelled); (c) the energy budget at beta_max
    of the first liquid on its wettest wall; (d) the contact time of the
    rebounding drops against Richard et al. 2002's 2.6 sqrt(rho R^3/sigma).

    Parameters
    ----------
    frame : pandas.DataFrame
        Rows of one dimension and resolution.
    path : str, optional
        Where to save the figure.
    """
    from .impact_map import correlations
    from .liquids import liquid as preset
    from .regimes import MUNDO_THRESHOLD

    ok = frame[frame.error == ""] if "error" in frame else frame
    refs = correlations(ok) if len(ok) else ok
    liquids = list(dict.fromkeys(frame.liquid))
    dims = sorted(set(frame.dim))
    fig = _figure(14, 8.5)
    grid = fig.add_gridspec(2, max(3, len(liquids)))
    ax = fig.add_subplot(grid[0, 0])
    we_line = np.geomspace(max(1.0, frame.we.min() / 1.5), frame.we.max() * 1.5, 60)
    ax.plot(we_line, 0.9 * we_line**0.25, "k-", lw=1, label="Clanet 0.9 We^1/4 (3D)")
    theta0 = frame.contact_angle_deg.min()
    for c, name in zip(_COLOURS, liquids):
        rows = refs[(refs.liquid == name) & (refs.contact_angle_deg == theta0)]
        if len(rows):
            ax.plot(rows.we, rows.beta_max, "o-", color=c, label=f"{name}, Oh = {rows.oh.iloc[0]:.3g}")
        lq = preset(name)
        d0 = float(frame.diameter_m.iloc[0])
        re = [lq.reynolds(w, d0) for w in we_line]
        p = we_line * np.asarray(re) ** -0.4
        ax.plot(we_line, np.asarray(re) ** 0.2 * np.sqrt(p) / (1.24 + np.sqrt(p)), "--", color=c, lw=0.8)
        pf = np.sqrt((we_line + 12) / (3 * (1 - math.cos(math.radians(theta0))) + 4 * we_line / np.sqrt(re)))
        ax.plot(we_line, pf, ":", color=c, lw=0.8)
    ax.set(xscale="log", xlabel="We", ylabel="beta_max")
    ax.set_title(f"(a) beta_max, {theta0:g} deg, {'/'.join(f'{d}D' for d in dims)} (3D: -- Laan, : Pasandideh-Fard)", fontsize=8)
    ax.legend(fontsize=7)
    for col, name in enumerate(liquids):
        ax = fig.add_subplot(grid[1, col])
        rows = ok[ok.liquid == name]
        for reg, (mk, c) in _REGIME_MARKERS.items():
            sel = rows[rows.regime == reg]
            ax.scatter(sel.we, sel.contact_angle_deg, marker=mk, color=c, s=60, label=reg)
        failed = frame[(frame.liquid == name) & (frame.error != "")] if "error" in frame else rows[:0]
        ax.scatter(failed.we, failed.contact_angle_deg, marker="x", color="k", s=50, label="stopped")
        lq = preset(name)
        d0 = float(frame.diameter_m.iloc[0])
        k = np.array([math.sqrt(w) * lq.reynolds(w, d0) ** 0.25 for w in we_line])
        if (k > MUNDO_THRESHOLD).any():
            ax.axvline(we_line[np.argmax(k > MUNDO_THRESHOLD)], color="tab:red", ls=":", lw=1)
        ax.set(xscale="log", xlabel="We", ylabel="contact angle (deg)")
        ax.set_title(f"(b) regimes, {name}", fontsize=9)
        if col == 0:
            ax.legend(fontsize=7, title="dotted: Mundo K = 57.7", title_fontsize=7)
    ax = fig.add_subplot(grid[0, 1])
    rows = ok[(ok.liquid == liquids[0]) & (ok.contact_angle_deg == theta0)].sort_values("we")
    bottom = np.zeros(len(rows))
    for key, c in (("kinetic", "tab:orange"), ("surface", "tab:blue"), ("dissipated", "tab:grey")):
        v = rows[f"energy_{key}"].to_numpy()
        ax.bar(np.arange(len(rows)), v, bottom=bottom, color=c, label=key)
        bottom += v
    ax.set_xticks(np.arange(len(rows)), [f"{w:g}" for w in rows.we])
    ax.set(xlabel="We", ylabel="share of the kinetic energy at contact")
    ax.set_title(f"(c) energy at beta_max, {liquids[0]}, {theta0:g} deg (sum: 1 + gravity work)", fontsize=9)
    ax.legend(fontsize=7)
    ax = fig.add_subplot(grid[0, 2])
    bounced = refs[refs.rebounds] if len(refs) else refs
    for c, name in zip(_COLOURS, liquids):
        sel = bounced[bounced.liquid == name]
        ax.plot(sel.we, sel.contact_time_star, "^", color=c, label=name)
    d0 = float(frame.diameter_m.iloc[0])
    water = preset(liquids[0])
    tc = [2.6 * math.sqrt(water.density * (d0 / 2) ** 3 / water.surface_tension) * water.impact_speed(w, d0) / d0
          for w in we_line]
    ax.plot(we_line, tc, "k-", lw=1, label="Richard 2.6 sqrt(rho R^3/sigma) (3D)")
    ax.set(xscale="log", xlabel="We", ylabel="contact time t*")
    ax.set_title("(d) contact time of rebounding drops", fontsize=9)
    ax.legend(fontsize=7)
    return _save(fig, path)
