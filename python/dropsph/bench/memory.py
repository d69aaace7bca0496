"""Peak resident memory per particle of a 2D scene with every effect on.

Each size runs in a fresh interpreter (``python -m dropsph.bench.memory
--child N``), so one measurement cannot inherit another's peak. The child
reads ``ru_maxrss`` twice: after importing dropsph and numpy (the
interpreter baseline) and after building the scene and stepping it. Both
the total peak and the peak above the baseline are reported per particle
(fluid + wall): the target (300 bytes per particle) is about the second,
the first is what a user's process really holds. docs/performance.md
(section 6) lists what the core holds per particle for this scene.
"""

from __future__ import annotations

import argparse
import json
import resource
import subprocess
import sys
from typing import Dict, List

EVERY_EFFECT = dict(formulation="riemann", xsph=0.3, shepard_every=20, gradient_correction=True,
                    energy=True, viscosity=1e-3, surface_tension=0.0728, artificial_viscosity=0.02, shifting=2.0)


def _maxrss_bytes() -> int:
    # Linux reports ru_maxrss in KiB
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024


def child(n_fluid: int, steps: int) -> Dict[str, float]:
    """Build and step the scene in this process and report its peak RSS.

    Parameters
    ----------
    n_fluid : int
        Approximate number of fluid particles.
    steps : int
        Steps after the build.

    Returns
    -------
    dict
        Particle counts, baseline and peak resident memory in bytes, bytes
        per particle (total and above the interpreter baseline), passes.
    """
    import math

    from .. import Simulation, scenes

    base = _maxrss_bytes()
    a = 0.05715
    # the a x 2a column holds 2 k^2 particles at dx = a/k (a whole number of
    # cells per a keeps the tank walls whole)
    dx = a / max(4, round(math.sqrt(n_fluid / 2)))
    sim = Simulation(scenes.dam_break(dx=dx, **EVERY_EFFECT))
    sim.step(steps)
    peak = _maxrss_bytes()
    n = sim.n_particles
    return dict(n_fluid=sim.n_fluid, n_particles=n, steps=steps, baseline_bytes=base, peak_bytes=peak,
                bytes_per_particle=peak / n, bytes_per_particle_above_baseline=(peak - base) / n,
                passes=",".join(name for name, _ in sim.passes()))


def measure(n_fluid: int, steps: int) -> Dict[str, float]:
    """Run :func:`child` in a fresh interpreter, so earlier sizes cannot
    inflate the peak.

    Parameters
    ----------
    n_fluid : int
        Approximate number of fluid particles.
    steps : int
        Steps after the build.

    Returns
    -------
    dict
        The child's report.
    """
    out = subprocess.run([sys.executable, "-m", "dropsph.bench.memory", "--child", str(n_fluid), "--steps", str(steps)],
                         check=True, capture_output=True, text=True).stdout
    return json.loads(out.strip().splitlines()[-1])


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Register the ``bench memory`` options.

    Parameters
    ----------
    p : argparse.ArgumentParser
        The sub-command's parser.
    """
    p.add_argument("--sizes", type=int, nargs="+", default=[100_000, 1_000_000],
                   help="particle counts, each measured in a fresh interpreter")
    p.add_argument("--steps", type=int, default=3, help="steps after the build (the first list build is the peak)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Measure every size and print one line each.

    Parameters
    ----------
    args : argparse.Namespace
        ``sizes`` (fluid particles) and ``steps``.

    Returns
    -------
    int
        Exit status 0.
    """
    print("2D dam break, every effect on (Riemann, XSPH, Shepard, gradient correction, energy, Morris viscosity, "
          "surface tension (CSF, the default model), artificial pressure, shifting); peak RSS (ru_maxrss) in a "
          "fresh interpreter")
    rows: List[Dict[str, float]] = []
    for n in args.sizes:
        r = measure(n, args.steps)
        rows.append(r)
        print(f"  particles={r['n_particles']:>8d} (fluid {r['n_fluid']})  peak {r['peak_bytes'] / 2**20:8.1f} MiB  "
              f"baseline {r['baseline_bytes'] / 2**20:6.1f} MiB  {r['bytes_per_particle']:6.0f} B/particle total, "
              f"{r['bytes_per_particle_above_baseline']:6.0f} B/particle above the baseline")
    print(f"  passes: {rows[-1]['passes']}" if rows else "")
    return 0


def main(argv: List[str] | None = None) -> int:
    """Entry point of ``python -m dropsph.bench.memory`` (also the child).

    Parameters
    ----------
    argv : list of str, optional
        Command-line arguments (default ``sys.argv[1:]``).

    Returns
    -------
    int
        Exit status.
    """
    p = argparse.ArgumentParser(prog="python -m dropsph.bench.memory")
    p.add_argument("--child", type=int, default=0)
    p.add_argument("--steps", type=int, default=3)
    p.add_argument("--sizes", type=int, nargs="+", default=[100_000, 1_000_000])
    a = p.parse_args(argv)
    if a.child:
        print(json.dumps(child(a.child, a.steps)))
        return 0
    return run(a)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
