"""Benchmarks (run by hand, never timed in tests).

* ``python -m dropsph bench throughput``: particle-steps per second of the 2D
  dam break at several sizes and thread counts.
* ``python -m dropsph bench peers``: time to solution against PySPH on its
  own 2D dam break (installs PySPH into a private virtual environment).
* ``python -m dropsph bench memory``: peak RSS per particle of a 2D scene
  with every effect on, each size in a fresh interpreter.
* ``python -m dropsph bench accuracy``: error against reference answers and
  cost, side by side, for every accuracy option.
* ``python -m dropsph bench all``: every figure of the performance targets in
  one run, written to ``docs/benchmarks.md`` (``--quick``: a smoke test).
"""

from __future__ import annotations

import argparse
from typing import List, Optional


def add_subcommands(sub: "argparse._SubParsersAction[argparse.ArgumentParser]") -> None:
    """Register ``bench {throughput,peers,accuracy,memory,all}`` on a parent parser.

    Parameters
    ----------
    sub : argparse sub-parsers action
        The parent's ``add_subparsers()`` result.
    """
    from . import accuracy, memory, peers, summary, throughput

    p = sub.add_parser("bench", help="benchmarks: throughput, peers, accuracy, memory, all")
    bsub = p.add_subparsers(dest="bench", required=True)
    throughput.add_arguments(bsub.add_parser("throughput", help="particle-steps per second"))
    peers.add_arguments(bsub.add_parser("peers", help="time to solution against PySPH"))
    accuracy.add_arguments(bsub.add_parser("accuracy", help="accuracy vs cost study"))
    memory.add_arguments(bsub.add_parser("memory", help="peak RSS per particle, every effect on (2D)"))
    summary.add_arguments(bsub.add_parser("all", help="every performance figure in one run -> docs/benchmarks.md"))


def main(argv: Optional[List[str]] = None) -> int:
    """``python -m dropsph.bench`` entry point.

    Parameters
    ----------
    argv : list of str, optional
        Arguments after ``bench`` (default ``sys.argv[1:]``).

    Returns
    -------
    int
        Exit code.
    """
    parser = argparse.ArgumentParser(prog="python -m dropsph.bench")
    sub = parser.add_subparsers(dest="command", required=True)
    add_subcommands(sub)
    args = parser.parse_args(["bench"] + list(argv) if argv is not None else None)
    return int(args.func(args) or 0)
