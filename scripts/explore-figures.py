#!/usr/bin/env python3
"""Issue 7's figures from the summaries of scripts/explore-bench.sh.

    scripts/explore-figures.py SUMMARY_DIR OUT_SVG

SUMMARY_DIR holds summary.json files (RUN/summary.json or RUN.json). Prints, per world and
planner, the means over seeds (final surface coverage, T50/T80/T95 where every seed reached
it, flight time, path, compute per round, contacts) and the particle planner's time to each
level against the best baseline's, then the same for T95 seed by seed; writes OUT_SVG,
surface coverage over mission time, one panel per world, one line per planner (the mean over
seeds, the range shaded).
"""
import json
import pathlib
import sys

COLOURS = {"particle": "#d62728", "fuel": "#9467bd", "frontier": "#1f77b4", "nbvp": "#2ca02c"}
LEVELS = ("t50_s", "t80_s", "t95_s")


def load(directory):
    files = list(pathlib.Path(directory).glob("*/summary.json")) + list(pathlib.Path(directory).glob("*.json"))
    runs = {}
    for f in files:
        s = json.loads(f.read_text())
        if "planner" in s and not s["termination"].startswith("running"):
            runs.setdefault((s["world"], s["planner"]), []).append(s)
    return runs


def mean(values):
    return sum(values) / len(values) if values else None


def level_time(runs, key):
    """The mean time to a level, only where every seed reached it (else None)."""
    times = [r[key] for r in runs]
    return None if any(t is None for t in times) else mean(times)


def table(runs):
    fmt = lambda v, f="{:.0f}": "-" if v is None else f.format(v)
    print("| world | planner | seeds | surface % | T50 s | T80 s | T95 s | flight s | path m | ms/round | contacts |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for (world, planner), rs in sorted(runs.items()):
        print(f"| {world} | {planner} | {len(rs)} | {fmt(mean([100 * r['final_coverage']['surface'] for r in rs]), '{:.1f}')} | "
              + " | ".join(fmt(level_time(rs, k)) for k in LEVELS)
              + f" | {fmt(mean([r['flight_time_s'] for r in rs]))} | {fmt(mean([r['path_length_m'] for r in rs]))} | "
              f"{fmt(mean([r['round_ms']['mean'] for r in rs]))} | {sum(r['collisions'] for r in rs)} |")
    print()
    print("| world | level | particle s | best baseline s | ratio (goal <= 0.7) |")
    print("|---|---|---|---|---|")
    for world in sorted({w for w, _ in runs}):
        for key in LEVELS:
            ours = level_time(runs.get((world, "particle"), []), key) if (world, "particle") in runs else None
            base = [(level_time(rs, key), p) for (w, p), rs in runs.items() if w == world and p != "particle"]
            base = [(t, p) for t, p in base if t is not None]
            best = min(base) if base else None
            ratio = f"{ours / best[0]:.2f}" if ours is not None and best else "-"
            print(f"| {world} | {key[1:3]} % | {'-' if ours is None else f'{ours:.0f}'} | "
                  f"{'-' if not best else f'{best[0]:.0f} ({best[1]})'} | {ratio} |")


def seeds(runs):
    """T95 seed by seed: the particle planner's against the best baseline's of the same seed."""
    print()
    print("| world | seed | particle T95 s | best baseline T95 s | ratio (goal <= 0.7) |")
    print("|---|---|---|---|---|")
    for world in sorted({w for w, _ in runs}):
        by_seed = {}
        for (w, planner), rs in runs.items():
            for r in rs if w == world else []:
                by_seed.setdefault(r["seed"], {})[planner] = r
        for seed, flights in sorted(by_seed.items()):
            if "particle" not in flights:
                continue
            ours = flights["particle"]["t95_s"]
            others = [r for p, r in flights.items() if p != "particle"]
            base = min(((r["t95_s"], r["planner"]) for r in others if r["t95_s"] is not None), default=None)
            ratio = "-"
            if ours is not None and base:
                ratio = f"{ours / base[0]:.2f}"
            elif ours is not None and others:  # no baseline got there within its flight
                ratio = f"< {ours / max(r['flight_time_s'] for r in others):.2f} (no baseline reached 95 %)"
            print(f"| {world} | {seed} | {'-' if ours is None else f'{ours:.0f}'} | "
                  f"{'-' if not base else f'{base[0]:.0f} ({base[1]})'} | {ratio} |")


def curve(runs, step=10.0):
    """Mean, min and max surface coverage over seeds at every `step` s (held after landing)."""
    end = max(r["coverage"][-1]["t"] for r in runs)
    out, t = [], 0.0
    while t <= end:
        vals = []
        for r in runs:
            before = [c["surface"] for c in r["coverage"] if c["t"] <= t]
            vals.append(before[-1] if before else 0.0)
        out.append((t, mean(vals), min(vals), max(vals)))
        t += step
    return out


def svg(runs, path):
    worlds = sorted({w for w, _ in runs})
    w, h, pad = 320, 220, 40
    cols = min(3, len(worlds))
    rows = (len(worlds) + cols - 1) // cols
    tmax = max(r["coverage"][-1]["t"] for rs in runs.values() for r in rs)
    parts = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{cols * w}" height="{rows * h + 30}" '
             'font-family="sans-serif" font-size="11">']
    for i, world in enumerate(worlds):
        ox, oy = (i % cols) * w, (i // cols) * h
        x = lambda t: ox + pad + (w - pad - 10) * t / tmax
        y = lambda f: oy + h - pad + (-(h - pad - 20)) * f
        parts.append(f'<text x="{ox + w / 2}" y="{oy + 14}" text-anchor="middle">{world}</text>')
        parts.append(f'<rect x="{x(0)}" y="{y(1)}" width="{x(tmax) - x(0)}" height="{y(0) - y(1)}" fill="none" stroke="#999"/>')
        for f in (0.5, 0.8, 0.95):
            parts.append(f'<line x1="{x(0)}" x2="{x(tmax)}" y1="{y(f)}" y2="{y(f)}" stroke="#ddd"/>'
                         f'<text x="{x(0) - 4}" y="{y(f) + 4}" text-anchor="end">{int(f * 100)}%</text>')
        parts.append(f'<text x="{x(tmax)}" y="{y(0) + 14}" text-anchor="end">{tmax:.0f} s</text>')
        for planner in sorted(p for ww, p in runs if ww == world):
            c = curve(runs[(world, planner)])
            colour = COLOURS.get(planner, "#555")
            band = [f"{x(t):.1f},{y(hi):.1f}" for t, _, _, hi in c] + [f"{x(t):.1f},{y(lo):.1f}" for t, _, lo, _ in reversed(c)]
            parts.append(f'<polygon points="{" ".join(band)}" fill="{colour}" opacity="0.15"/>')
            line = " ".join(f"{x(t):.1f},{y(m):.1f}" for t, m, _, _ in c)
            parts.append(f'<polyline points="{line}" fill="none" stroke="{colour}" stroke-width="1.5"/>')
    for k, (planner, colour) in enumerate(COLOURS.items()):
        parts.append(f'<text x="{20 + 110 * k}" y="{rows * h + 20}" fill="{colour}">— {planner}</text>')
    parts.append("</svg>")
    pathlib.Path(path).write_text("\n".join(parts) + "\n")


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    runs = load(sys.argv[1])
    if not runs:
        sys.exit(f"explore-figures: no finished summary in {sys.argv[1]}")
    table(runs)
    seeds(runs)
    svg(runs, sys.argv[2])


if __name__ == "__main__":
    main()
