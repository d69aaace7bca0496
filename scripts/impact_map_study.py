"""Run the impact map (dropsph.impact_map) and store its table.

    python scripts/impact_map_study.py --dim 2 --resolution 20 --out docs/impact_map
    python scripts/impact_map_study.py --dim 3 --resolution 20 --we 10 30 100 --angles 90 160 \
        --liquids water glycerol50 --out docs/impact_map

Writes ``impact_map_<dim>d.csv`` (and ``.parquet``) and the sampled series
``impact_map_<dim>d_series.csv`` in ``--out``, with the
command, date, core count and load in ``impact_map_<dim>d.txt``.
"""

import argparse
import datetime
import os
import sys
import tempfile
import time

import pandas as pd

from dropsph import impact_map


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--dim", type=int, default=2)
    ap.add_argument("--resolution", type=int, default=20)
    ap.add_argument("--we", type=float, nargs="+", default=[10, 30, 100, 300])
    ap.add_argument("--liquids", nargs="+", default=["water", "ethanol", "glycerol50", "glycerol80"])
    ap.add_argument("--angles", type=float, nargs="+", default=[60.0, 90.0, 160.0])
    ap.add_argument("--t-end", type=float, default=15.0, help="end of each run in t*")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", default="docs/impact_map")
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)
    load0 = os.getloadavg()
    t0 = time.time()
    # one We at a time, saved as it finishes, so that a long 3D study keeps
    # what it measured if it is stopped
    frames, series = [], []
    for we in args.we:
        with tempfile.TemporaryDirectory() as tmp:
            part = impact_map.impact_map(we=[we], liquids=args.liquids, contact_angles=args.angles,
                                         dims=(args.dim,), resolutions=(args.resolution,),
                                         t_end_star=args.t_end, max_workers=args.workers, out=tmp)
            path = os.path.join(tmp, "impact_map_series.csv")
            s = pd.read_csv(path) if os.path.exists(path) else None  # absent if every worker died
        if s is not None:
            keys = part[["we", "liquid", "contact_angle_deg"]].reset_index(drop=True)
            series.append(keys.iloc[s.case].reset_index(drop=True).join(s.drop(columns="case")))
        frames.append(part)
        frame = pd.concat(frames, ignore_index=True).sort_values(["liquid", "contact_angle_deg", "we"],
                                                                 kind="stable")
        frame.to_csv(os.path.join(args.out, f"impact_map_{args.dim}d.csv"), index=False)
        frame.to_parquet(os.path.join(args.out, f"impact_map_{args.dim}d.parquet"), index=False)
        if series:
            pd.concat(series, ignore_index=True).to_csv(
                os.path.join(args.out, f"impact_map_{args.dim}d_series.csv"), index=False)
    wall = time.time() - t0
    with open(os.path.join(args.out, f"impact_map_{args.dim}d.txt"), "w") as f:
        f.write(f"date: {datetime.date.today().isoformat()}\n")
        f.write(f"command: python scripts/impact_map_study.py {' '.join(sys.argv[1:])}\n")
        f.write(f"cases: {len(frame)}, wall time {wall:.0f} s on {os.cpu_count()} cores, {args.workers} workers\n")
        f.write(f"load average at start {load0[0]:.1f}, at end {os.getloadavg()[0]:.1f}\n")
    print(frame[["we", "liquid", "contact_angle_deg", "beta_max", "recoil_ratio", "contact_time_star",
                 "splash_fragments", "regime", "run_time_s", "error"]].to_string())


if __name__ == "__main__":
    main()
