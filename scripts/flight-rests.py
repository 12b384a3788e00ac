#!/usr/bin/env python3
"""Where a flight's time went, from an `nbv explore` output folder's trajectory.csv.

    python3 scripts/flight-rests.py [--vmax 2] RUN_DIR...

Up to the end of exploration (summary.json's exploration_time_s): the mean speed, the time
turning in place, the hops between rests (the vehicle's speed falling to a minimum below
0.25 m/s) with their lengths, and the time those hops took against their length at vmax. Our
timed trajectories fly every route from rest to rest, FUEL's fly on through their viewpoints:
this says what the rests cost (docs/benchmarks.md, FUEL's check).
"""
import argparse
import csv
import json
import math
import pathlib
import statistics
import sys


def samples(run):
    """(t, position, yaw) up to the end of exploration."""
    end = json.loads((run / "summary.json").read_text()).get("exploration_time_s") or math.inf
    with open(run / "trajectory.csv") as f:
        rows = [(float(r["t_s"]), (float(r["x_m"]), float(r["y_m"]), float(r["z_m"])), float(r["yaw_rad"]))
                for r in csv.DictReader(f)]
    return [r for r in rows if r[0] <= end]


def report(run, vmax):
    rows = samples(run)
    steps = [(b[0] - a[0], math.dist(a[1], b[1]), abs(math.remainder(b[2] - a[2], 2 * math.pi)))
             for a, b in zip(rows, rows[1:]) if b[0] > a[0]]
    speed = [d / dt for dt, d, _ in steps]
    turning = sum(dt for (dt, _, dyaw), v in zip(steps, speed) if v < 0.05 and dyaw / dt > 0.05)
    hops, length, start = [], 0.0, 0.0
    for i, (dt, d, _) in enumerate(steps):
        length += d
        is_rest = speed[i] < 0.25 and speed[i] <= speed[i - 1 if i else 0] and speed[i] <= speed[min(i + 1, len(speed) - 1)]
        t = rows[i + 1][0]
        if is_rest and length > 0.05:
            hops.append((length, t - start))
        if is_rest:
            length, start = 0.0, t
    lengths = [h for h, _ in hops]
    duration = rows[-1][0] - rows[0][0]
    total = sum(d for _, d, _ in steps)
    print(f"{run.name}: {duration:.0f} s, {total:.0f} m, mean speed {total / duration:.2f} m/s, "
          f"turning in place {turning:.0f} s; {len(hops)} hops between rests, median "
          f"{statistics.median(lengths) if lengths else 0:.2f} m, taking {sum(t for _, t in hops):.0f} s "
          f"against {sum(lengths) / vmax:.0f} s at vmax")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--vmax", type=float, default=2.0, help="the mission's planning.flight.vmax_mps")
    ap.add_argument("runs", nargs="+", type=pathlib.Path)
    a = ap.parse_args()
    for run in a.runs:
        try:
            report(run, a.vmax)
        except (OSError, KeyError, ValueError) as e:
            sys.exit(f"flight-rests: {run}: {type(e).__name__}: {e}")


if __name__ == "__main__":
    main()
