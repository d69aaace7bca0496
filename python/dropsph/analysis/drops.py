"""Free-drop measures (docs/theory.md §7.4, §11.2-11.3): the Laplace fit,
the interior pressure, the mode-2 deformation and its damped-cosine fit.
"""

from __future__ import annotations

import math
from typing import Any, Dict, Optional, Sequence, Tuple

import numpy as np
from scipy import special

def laplace_fit(radii: Sequence[float], pressures: Sequence[float], dim: int) -> Dict[str, float]:
    """Least-squares Laplace law p_in = p_inf + k sigma_num / R (docs/theory.md
    §7.4), k = 1 in 2D and 2 in 3D.

    Parameters
    ----------
    radii : sequence of float
        Drop radii R in m.
    pressures : sequence of float
        Interior pressures in Pa, one per radius.
    dim : int
        2 or 3.

    Returns
    -------
    dict
        ``p_inf`` (Pa, the bulk offset), ``sigma_num`` (N/m, the measured
        surface tension: the slope over k), ``r2`` (coefficient of
        determination) and ``max_residual`` (Pa).
    """
    R = np.asarray(radii, dtype=float)
    p = np.asarray(pressures, dtype=float)
    k = 1.0 if dim == 2 else 2.0
    A = np.stack([np.ones_like(R), k / R], axis=1)
    (p_inf, sigma_num), *_ = np.linalg.lstsq(A, p, rcond=None)
    res = p - A @ np.array([p_inf, sigma_num])
    ss = float(np.sum((p - p.mean()) ** 2))
    r2 = 1.0 - float(np.sum(res**2)) / ss if ss > 0 else float("nan")
    return dict(p_inf=float(p_inf), sigma_num=float(sigma_num), r2=r2, max_residual=float(np.abs(res).max()))


def mean_interior_pressure(sim: Any, centre: Optional[Sequence[float]] = None, radius: Optional[float] = None,
                           include_virial: bool = False) -> float:
    """Mean fluid pressure (Pa) within R/2 of the drop centre (docs/theory.md §7.4).

    Parameters
    ----------
    sim : Simulation
        A drop scene.
    centre : sequence of float, optional
        Centre in m (default: the fluid's centre of mass).
    radius : float, optional
        Drop radius R in m (default ``meta["radius"]``).
    include_virial : bool
        Add the pairwise surface-tension model's virial pressure
        (``sim.virial_pressures``, when present): such a force carries part
        of the stress itself, so Laplace's law holds for p_EOS + p_vir.
    """
    fl = np.asarray(sim.kinds) == 0
    x = np.asarray(sim.positions)[fl]
    p = np.asarray(sim.pressures)[fl]
    if include_virial and sim.virial_pressures is not None:
        p = p + np.asarray(sim.virial_pressures)
    c = x.mean(axis=0) if centre is None else np.asarray(centre, dtype=float)
    R = sim.scene.meta["radius"] if radius is None else radius
    sel = np.linalg.norm(x - c, axis=1) < 0.5 * R
    return float(p[sel].mean())


def mode2_deformation(sim: Any) -> float:
    """Mode-2 deformation q = <x^2> - <y^2> of the fluid about its centroid
    (mass-weighted), in m^2 (docs/theory.md §11.3).

    q is proportional to the mode-2 amplitude of a drop and, unlike the
    extents, does not jump by whole particle spacings as surface particles
    move, so it can be fitted by :func:`fit_damped_cosine`.

    Parameters
    ----------
    sim : Simulation
        A drop scene (2D or 3D; the x-y plane is used).
    """
    fl = np.asarray(sim.kinds) == 0
    x = np.asarray(sim.positions)[fl]
    m = np.asarray(sim.masses)[fl]
    d = x - (m[:, None] * x).sum(axis=0) / m.sum()
    return float((m * (d[:, 0] ** 2 - d[:, 1] ** 2)).sum() / m.sum())


def mode2_series(sim: Any, periods: float, samples_per_period: int = 40) -> Tuple[np.ndarray, np.ndarray]:
    """Step an oscillating drop and sample its mode-2 deformation.

    Parameters
    ----------
    sim : Simulation
        A drop whose ``scene.meta["period"]`` is the theoretical period T
        (``scenes.oscillating_drop``).
    periods : float
        How many periods T to run.
    samples_per_period : int
        Samples per period, taken at k T / samples_per_period.

    Returns
    -------
    (t, q) : arrays of float
        Times in s (the first sample is the starting state) and
        :func:`mode2_deformation` at each.
    """
    T = sim.scene.meta["period"]
    ts, qs = [sim.time], [mode2_deformation(sim)]
    for k in range(1, int(periods * samples_per_period) + 1):
        sim.run(k * T / samples_per_period)
        ts.append(sim.time)
        qs.append(mode2_deformation(sim))
    return np.array(ts), np.array(qs)


def fit_damped_cosine(t: Sequence[float], q: Sequence[float], omega0: float, gamma0: float,
                      iterations: int = 200) -> Tuple[float, float, float, float, float, float]:
    """Least-squares fit q = A exp(-g t) cos(w t + phi) + c (Levenberg-Marquardt).

    The fit starts from the theory's angular frequency and decay rate, with
    A, phi and c from the linear least-squares problem at those values, so
    it converges to the oscillation near the theory rather than to a
    harmonic of the sampling.

    Parameters
    ----------
    t : sequence of float
        Sample times in s.
    q : sequence of float
        Signal, e.g. :func:`mode2_deformation`.
    omega0 : float
        Starting angular frequency in rad/s.
    gamma0 : float
        Starting amplitude decay rate in 1/s.
    iterations : int
        Maximum Levenberg-Marquardt iterations.

    Returns
    -------
    tuple of float
        ``(w, g, A, phi, c, rms)``: fitted angular frequency (rad/s), decay
        rate (1/s), amplitude, phase, offset and the rms residual (units of
        q). An rms residual comparable to ``|A|`` means the signal is not a
        damped oscillation and ``w`` is not a period.
    """
    t = np.asarray(t, float)
    q = np.asarray(q, float)
    # linear start for A, phi, c at the theory's omega and gamma
    e = np.exp(-gamma0 * t)
    M = np.stack([e * np.cos(omega0 * t), -e * np.sin(omega0 * t), np.ones_like(t)], axis=1)
    (a, b, c), *_ = np.linalg.lstsq(M, q, rcond=None)
    p = np.array([math.hypot(a, b), gamma0, omega0, math.atan2(b, a), c])

    def model(p: np.ndarray) -> np.ndarray:
        A, g, w, phi, c = p
        return A * np.exp(-g * t) * np.cos(w * t + phi) + c

    lam = 1e-3
    r = q - model(p)
    for _ in range(iterations):
        A, g, w, phi, c = p
        ex = np.exp(-g * t)
        co, si = np.cos(w * t + phi), np.sin(w * t + phi)
        J = np.stack([ex * co, -t * A * ex * co, -t * A * ex * si, -A * ex * si, np.ones_like(t)], axis=1)
        H = J.T @ J
        step = np.linalg.solve(H + lam * np.diag(np.diag(H)), J.T @ r)
        p_new = p + step
        r_new = q - model(p_new)
        if r_new @ r_new < r @ r:
            p, r, lam = p_new, r_new, lam * 0.3
            if np.linalg.norm(step[1:3] / np.array([max(abs(p[1]), 1.0), p[2]])) < 1e-10:
                break
        else:
            lam *= 10
    A, g, w, phi, c = p
    return float(w), float(g), float(A), float(phi), float(c), float(np.sqrt(np.mean(r**2)))


def viscous_drop_mode(dim: int, radius: float, rest_density: float, surface_tension: float, viscosity: float,
                      n: int = 2, guess: Optional[complex] = None) -> Tuple[float, float]:
    """Angular frequency and amplitude decay rate of the linear mode n of a
    free viscous drop, from its dispersion relation (docs/theory.md §11.3).

    The flow is a potential part (which carries the pressure) plus a
    vortical part that obeys the unsteady Stokes equation, so a mode
    exp(s t) has the vortical profile J_n(k r) (2D) or j_n(k r) (3D) with
    k^2 = -s/nu. No shear stress and the normal stress balanced by sigma
    times the curvature change at r = R give a 2x2 system whose determinant
    vanishes at s = -decay + i omega (Reid 1960 and Chandrasekhar 1961,
    §98, in 3D; the same construction with a stream function in 2D). For
    nu -> 0 it tends to Rayleigh's omega and Lamb's decay, 2 n (n - 1) nu/R^2
    (2D) or (n - 1)(2 n + 1) nu/R^2 (3D); at finite viscosity the boundary
    layer at the surface lowers both, by a relative amount of order
    sqrt(nu/(omega R^2)).

    Parameters
    ----------
    dim : int
        2 (a liquid cylinder) or 3 (a drop).
    radius, rest_density, surface_tension, viscosity : float
        R (m), rho (kg/m^3), sigma (N/m) and mu (Pa s).
    n : int
        Mode number (2: the ellipse).
    guess : complex, optional
        Start of the root search for s = -decay + i omega (default: Rayleigh's
        omega with Lamb's decay). An overdamped drop needs a real guess.

    Returns
    -------
    tuple of float
        ``(omega, decay)`` in rad/s and 1/s.
    """
    if dim not in (2, 3):
        raise ValueError(f"dim must be 2 or 3, got {dim}")
    R, rho, sigma, mu = float(radius), float(rest_density), float(surface_tension), float(viscosity)
    nu = mu / rho
    if dim == 2:
        omega0 = math.sqrt((n**3 - n) * sigma / (rho * R**3))
        lamb = 2 * n * (n - 1) * nu / R**2
        stiffness = sigma * (n * n - 1) / R**2
    else:
        omega0 = math.sqrt(n * (n - 1) * (n + 2) * sigma / (rho * R**3))
        lamb = (n - 1) * (2 * n + 1) * nu / R**2
        stiffness = sigma * (n - 1) * (n + 2) / R**2
    if nu == 0.0:
        return omega0, 0.0

    def determinant(s: complex) -> complex:
        k = np.sqrt(-s / nu + 0j)
        z = k * R
        if dim == 2:
            # u = grad(A r^n e^{in th}) + curl(B J_n(k r) e^{in th} z^)
            J, dJ = special.jv(n, z), k * special.jvp(n, z)
            ddJ = k * k * special.jvp(n, z, 2)
            ur = (n * R**(n - 1), 1j * n / R * J)
            ut = (1j * n * R**(n - 1), -dJ)
            dur = (n * (n - 1) * R**(n - 2), 1j * n * (dJ / R - J / R**2))
            dut = (1j * n * (n - 1) * R**(n - 2), -ddJ)
            shear = [1j * n * ur[c] / R + dut[c] - ut[c] / R for c in (0, 1)]
        else:
            # u_r = f(r) Y, u_tangential = g(r) r grad_s Y; potential A r^n,
            # poloidal curl curl(r chi), chi = B j_n(k r)
            j, dj = special.spherical_jn(n, z), k * special.spherical_jn(n, z, derivative=True)
            # (r chi)' = chi + r chi', (r chi)'' = 2 chi' + r chi''
            ddj = k * k * (-(2.0 / z) * special.spherical_jn(n, z, derivative=True)
                           - (1.0 - n * (n + 1) / (z * z)) * j)
            ll = n * (n + 1)
            ur = (n * R**(n - 1), ll * j / R)
            g = (R**(n - 1), (j + R * dj) / R)
            dur = (n * (n - 1) * R**(n - 2), ll * (dj / R - j / R**2))
            dg = ((n - 1) * R**(n - 2), (2 * dj + R * ddj) / R - (j + R * dj) / R**2)
            shear = [dg[c] - g[c] / R + ur[c] / R for c in (0, 1)]
        # p' = -rho s A R^n = sigma-stiffness * eta + 2 mu du_r/dr, eta = u_r/s
        normal = [(-rho * s * R**n if c == 0 else 0.0) - stiffness * ur[c] / s - 2 * mu * dur[c] for c in (0, 1)]
        return shear[0] * normal[1] - shear[1] * normal[0]

    s = complex(-lamb, omega0) if guess is None else complex(guess)
    step = 1e-6 * omega0
    for _ in range(100):
        f = determinant(s)
        df = (determinant(s + step) - determinant(s - step)) / (2 * step)
        ds = f / df
        s -= ds
        if abs(ds) < 1e-12 * omega0:
            break
    else:
        raise RuntimeError("viscous_drop_mode: the dispersion relation did not converge")
    return float(abs(s.imag)), float(-s.real)
