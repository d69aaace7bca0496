"""Command line: ``python -m dropsph <command> ...`` (also the ``dropsph`` script).

Commands
--------
impact
    The main job: the paper's drop impact for one or more Weber numbers
    (docs/theory.md §10), writing figures, time series and a summary.

Adding a command
----------------
Write ``_configure_NAME(parser)`` (adds the arguments) and ``_run_NAME(args)``
(does the work, returns the exit code), then register both with
:func:`register` at the bottom of this module (or from another module, as
long as it is imported before :func:`main` builds the parser)::

    register("bench", "time one step of the dam break", _configure_bench, _run_bench)

:func:`main` builds one argparse sub-parser per registered command and
dispatches to its run function.

Errors
------
A command that fails (a bad argument value, an output folder that cannot be
written, a scene the core rejects) prints one line, ``dropsph: error: ...``,
and exits with status 2, like argparse's own usage errors; ``--debug`` shows
the traceback instead. Output folders are checked before any simulation
starts, so a typo in ``--out`` costs nothing.
"""

from __future__ import annotations

import argparse
import os
import sys
from dataclasses import dataclass
from typing import Any, Callable, Dict, NoReturn, Optional, Sequence

# ------------------------------------------------------------ registry


@dataclass
class Command:
    """A registered sub-command of ``python -m dropsph``.

    Parameters
    ----------
    name : str
        The sub-command word.
    help : str
        One-line help.
    configure : callable
        ``configure(parser)`` adds its arguments.
    run : callable
        ``run(args) -> int`` does the work and returns the exit code.
    """
    name: str
    help: str
    configure: Callable[[argparse.ArgumentParser], None]
    run: Callable[[argparse.Namespace], int]


COMMANDS: Dict[str, Command] = {}


def register(name: str, help: str, configure: Callable[[argparse.ArgumentParser], None],
             run: Callable[[argparse.Namespace], int]) -> None:
    """Add a sub-command (see the module docstring).

    Parameters
    ----------
    name : str
        The sub-command word.
    help : str
        One-line help shown by ``--help``.
    configure : callable
        ``configure(parser)`` adds the command's arguments.
    run : callable
        ``run(args) -> int`` does the work and returns the exit code.
    """
    COMMANDS[name] = Command(name, help, configure, run)


class HelpFormatter(argparse.ArgumentDefaultsHelpFormatter):
    """Shows every option's default in ``--help``, except where the help
    text already says it (in words, e.g. "default: all cores")."""

    def _get_help_string(self, action: argparse.Action) -> str:
        text = action.help or ""
        if "default" in text.lower():
            return text
        return super()._get_help_string(action) or ""


class _Parser(argparse.ArgumentParser):
    """argparse's parser with its usage errors on one line, like the
    commands' own errors (sub-parsers are of the same class)."""

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{self.prog}: error: {message} (--help shows the usage)\n")


def _add_debug(p: argparse.ArgumentParser, default: Any) -> None:
    p.add_argument("--debug", action="store_true", default=default,
                   help="show the traceback of an error instead of a one-line message")


def build_parser() -> argparse.ArgumentParser:
    """The argparse parser with one sub-parser per registered command."""
    parser = _Parser(
        prog="python -m dropsph",
        description="dropsph: Riemann-SPH with surface tension (CSF, or the paper's IIF) for drop impact on walls.",
        formatter_class=HelpFormatter,
    )
    from . import __version__

    parser.add_argument("--version", action="version", version=f"dropsph {__version__}")
    parser.add_argument("--threads", type=int, default=None,
                        help="worker threads of the core (default: RAYON_NUM_THREADS or all cores)")
    _add_debug(parser, False)
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for cmd in COMMANDS.values():
        p = sub.add_parser(cmd.name, help=cmd.help, description=cmd.help, formatter_class=HelpFormatter)
        cmd.configure(p)
        # also after the command word; SUPPRESS keeps a --debug given before it
        _add_debug(p, argparse.SUPPRESS)
        p.set_defaults(_run=cmd.run)
    return parser


class CommandError(Exception):
    """A command cannot run as asked (e.g. its output folder is not
    writable): :func:`main` prints the message and exits with status 2."""


def check_writable_dir(path: str, option: str = "--out") -> None:
    """Create the folder ``path`` if needed and check that files can be
    written in it, so a command fails before its simulations, not after.

    Parameters
    ----------
    path : str
        The output folder.
    option : str
        The option that named it, for the message.

    Raises
    ------
    CommandError
        If the folder cannot be created or written to.
    """
    from .io import ensure_writable_dir

    try:
        ensure_writable_dir(path)
    except OSError as exc:
        raise CommandError(f"{option} {path}: not a writable folder ({exc.strerror or exc})") from None


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Parse the arguments and run the chosen command.

    Parameters
    ----------
    argv : sequence of str, optional
        Arguments (default ``sys.argv[1:]``).

    Returns
    -------
    int
        The command's exit code: 2 without a command or when it fails with
        an error (printed as one line; ``--debug`` raises it instead).
    """
    parser = build_parser()
    args = parser.parse_args(None if argv is None else list(argv))
    if getattr(args, "_run", None) is None:
        parser.print_help()
        return 2
    try:
        if args.threads is not None:
            from . import set_num_threads

            set_num_threads(args.threads)
        return int(args._run(args) or 0)
    except Exception as exc:
        if args.debug:
            raise
        # one line: a traceback buries the message a user can act on
        text = " ".join(str(exc).split()) if isinstance(exc, CommandError) else \
            f"{type(exc).__name__}: {' '.join(str(exc).split())}"
        print(f"dropsph: error: {text} (--debug shows the traceback)", file=sys.stderr)
        return 2


# ------------------------------------------------------------ impact


def _configure_impact(p: argparse.ArgumentParser) -> None:
    from .impact import DEFAULT_RESOLUTION, DEFAULT_WEBER

    p.add_argument("--we", type=float, nargs="+", default=list(DEFAULT_WEBER),
                   help="Weber numbers (default: the paper's 483 760)")
    p.add_argument("--resolution", type=int, default=DEFAULT_RESOLUTION,
                   help=f"particle spacings across the diameter D/dx (default {DEFAULT_RESOLUTION}; "
                        "docs/theory.md section 10.2 recommends 80 for converged results)")
    p.add_argument("--dim", type=int, choices=(2, 3), default=2, help="2 (planar, the paper) or 3")
    p.add_argument("--t-end", type=float, default=5.0, dest="t_end",
                   help="end of each run in t* = (t - t_imp) U / D (default 5)")
    p.add_argument("--out", default=os.path.join("out", "impact"), help="output folder (default out/impact)")
    p.add_argument("--probe-dt", type=float, default=1e-6, dest="probe_dt",
                   help="pressure-monitor sampling interval in s (default 1e-6)")
    p.add_argument("--sample-dt", type=float, default=0.01, dest="sample_dt",
                   help="spread-factor sampling interval in t* (default 0.01)")
    p.add_argument("--set", action="append", default=[], metavar="OPTION=VALUE", dest="overrides",
                   help="override a physics option or drop_impact parameter, e.g. --set tensile_correction=0.2 "
                        "--set kernel=wendland (repeatable; default: none)")
    p.add_argument("--paper", action="store_true",
                   help="paper-faithful solver: full acoustic Riemann solver (no limiter), Monaghan alpha 0.02, "
                        "the paper's IIF surface tension, no particle shifting")
    p.add_argument("--no-progress", action="store_true", dest="no_progress", help="no progress bar")
    p.add_argument("--vtk", action="store_true",
                   help="write ParaView frames of every run into OUT/vtk/we<We>/ (particles.pvd + .vtu files)")
    p.add_argument("--vtk-dt", type=float, default=0.05, dest="vtk_dt",
                   help="interval of the ParaView frames in t* (default 0.05)")


def _run_impact(args: argparse.Namespace) -> int:
    from .impact import run_impact
    from .impact_report import summary_table, write_outputs

    check_writable_dir(args.out)
    overrides = parse_overrides(args.overrides)
    physics = None
    if args.paper:
        from . import scenes

        physics = scenes.drop_impact(dim=args.dim, resolution=8, relax=False).physics.replace(
            riemann_limiter=False, artificial_viscosity=0.02, surface_tension_model="iif_paper", shifting=0.0)
    results = []
    failures: Dict[str, str] = {}
    for we in args.we:
        try:
            r = run_impact(we, dim=args.dim, resolution=args.resolution, t_end_star=args.t_end,
                           progress=not args.no_progress, physics=physics, sample_dt_star=args.sample_dt,
                           probe_dt=args.probe_dt, on_error="stop",
                           vtk=os.path.join(args.out, "vtk", f"we{we:g}") if args.vtk else None,
                           vtk_dt_star=args.vtk_dt, **overrides)
        except (RuntimeError, ValueError) as exc:  # a bad scene, or a failure before any step
            if args.debug:
                raise
            print(f"We {we:g}: FAILED: {type(exc).__name__}: {exc}", file=sys.stderr)
            failures[f"{we:g}"] = f"{type(exc).__name__}: {exc}"
            continue
        if r.error is not None:  # stopped by a stability guard: outputs up to there
            print(f"We {we:g}: STOPPED: {r.error}", file=sys.stderr)
            failures[f"{we:g}"] = r.error
        results.append(r)
    if results:
        paths = write_outputs(results, args.out, failures=failures)
        print(summary_table(results))
        print("wrote " + ", ".join(os.path.join(args.out, os.path.basename(x)) for x in paths))
    return 1 if failures else 0


def parse_overrides(items: Sequence[str]) -> Dict[str, Any]:
    """Parse ``--set OPTION=VALUE`` items.

    ``["a=1", "b=true", "c=wendland", "g=0,0"]`` ->
    ``{"a": 1.0, "b": True, "c": "wendland", "g": (0.0, 0.0)}``.

    Parameters
    ----------
    items : sequence of str
        ``OPTION=VALUE`` strings; values become bool, None, float, tuple of
        float or str (``shepard_every`` and ``resolution`` int).

    Returns
    -------
    dict

    Raises
    ------
    CommandError
        If an item has no ``=`` or no option name.
    """
    out: Dict[str, Any] = {}
    for item in items:
        key, sep, text = item.partition("=")
        if not sep or not key:
            raise CommandError(f"--set: expected OPTION=VALUE, got {item!r}")
        low = text.strip().lower()
        value: Any
        if low in ("true", "false"):
            value = low == "true"
        elif low in ("none", "null"):
            value = None
        else:
            try:
                parts = [float(v) for v in text.split(",")]
                value = tuple(parts) if "," in text else parts[0]
                if "," not in text and value == int(value) and key in ("shepard_every", "resolution"):
                    value = int(value)
            except ValueError:
                value = text
        out[key.strip()] = value
    return out


register("impact", "drop impact on a wall (the paper's case): figures, time series, summary",
         _configure_impact, _run_impact)


# ------------------------------------------------------------ bench, sweep


def _configure_bench(p: argparse.ArgumentParser) -> None:
    from .bench import accuracy, memory, peers, summary, throughput

    bsub = p.add_subparsers(dest="bench", required=True, metavar="BENCH")

    def add(name: str, help: str) -> argparse.ArgumentParser:
        q = bsub.add_parser(name, help=help, description=help, formatter_class=HelpFormatter)
        _add_debug(q, argparse.SUPPRESS)
        return q

    throughput.add_arguments(add("throughput", "particle-steps per second of the dam break"))
    peers.add_arguments(add("peers", "time to solution against PySPH (installs it privately)"))
    accuracy.add_arguments(add("accuracy", "accuracy vs cost of every option"))
    memory.add_arguments(add("memory", "peak RSS per particle, every effect on (2D)"))
    summary.add_arguments(add("all", "every performance figure in one run -> docs/benchmarks.md"))


def _run_bench(args: argparse.Namespace) -> int:
    if getattr(args, "out", None):
        check_writable_dir(args.out)
    if getattr(args, "output", None):
        check_writable_dir(os.path.dirname(os.path.abspath(args.output)), "--output")
    return int(args.func(args) or 0)


def _configure_sweep(p: argparse.ArgumentParser) -> None:
    p.add_argument("--we", type=float, nargs="+", default=[100.0, 200.0, 483.0, 760.0, 1000.0],
                   help="Weber numbers, one case each")
    p.add_argument("--resolution", type=int, default=20, help="particle spacings across the diameter D/dx")
    p.add_argument("--dim", type=int, choices=(2, 3), default=2, help="2 (planar) or 3")
    p.add_argument("--t-end", type=float, default=2.0, dest="t_end", help="end time in t* (default 2)")
    p.add_argument("--scheduler", default=None,
                   help="address of a dask.distributed scheduler (default: a local process pool)")
    p.add_argument("--out", default=os.path.join("out", "sweep"), help="output folder for sweep.csv")


def _sweep_t_end(sim: Any, t_star: float = 2.0) -> float:
    m = sim.scene.meta
    return m["impact_time"] + t_star * m["time_scale"]


def _run_sweep(args: argparse.Namespace) -> int:
    import functools

    from . import scenes
    from .sweep import sweep

    check_writable_dir(args.out)
    client = None
    if args.scheduler:
        from dask.distributed import Client

        client = Client(args.scheduler)
    factory = functools.partial(scenes.drop_impact, dim=args.dim, resolution=args.resolution)
    df = sweep(factory, {"we": args.we}, t_end=functools.partial(_sweep_t_end, t_star=args.t_end), client=client)
    os.makedirs(args.out, exist_ok=True)
    path = os.path.join(args.out, "sweep.csv")
    df.drop(columns=[c for c in ("traceback",) if c in df.columns]).to_csv(path, index=False)
    cols = [c for c in ("we", "spread_factor", "steps", "run_time_s", "error") if c in df.columns]
    print(df[cols].to_string(index=False))
    print(f"wrote {path}")
    return 0 if (df["error"] == "").all() else 1


register("bench", "benchmarks: throughput, peers, accuracy, memory, all", _configure_bench, _run_bench)
register("sweep", "drop-impact sweep over Weber numbers (local or Dask)", _configure_sweep, _run_sweep)

if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
