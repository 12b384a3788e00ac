#!/usr/bin/env python3
"""One compact row per flight from `nbv explore` summaries, for the tables in docs/data/.

    scripts/bench-rows.py [--tag K=V ...] SUMMARY_OR_DIR... > rows.jsonl
    scripts/bench-rows.py --table rows.jsonl [rows.jsonl ...]   # the markdown table of the rows
    scripts/bench-rows.py --ratios particle rows.jsonl...   # its T95 against the best other planner's, by world
    scripts/bench-rows.py --means rows.jsonl...   # means over seeds by world, planner (variant) and backend
    scripts/bench-rows.py --bench [--tag K=V ...] BENCH.json... > rows.jsonl   # `nbv bench --json` files
    scripts/bench-rows.py --variants rows.jsonl...   # scripts/ablation.sh's tables: rows by their variant tag

A DIR argument stands for every */summary.json and *.json summary below it. Each row keeps
what a table of docs/benchmarks.md reads: world, planner, seed, backend, final coverage,
T50/T80/T95, coverage at 150 and 300 s, flight time, path length, rounds (by goal), round
compute (mean, max), compute by stage, collisions, landed home, termination; tags (--tag
commit=abc1234 --tag machine=2-core) are added to every row. The raw summaries (with their
coverage curves) stay out of the tree.
"""
import argparse
import json
import pathlib
import sys


def coverage_at(curve, t):
    """Surface coverage at mission time t (the last sample at or before it)."""
    seen = [p["surface"] for p in curve if p["t"] <= t]
    return round(seen[-1], 4) if seen else None


def row(summary, tags):
    s = summary
    r = {
        "world": s["world"], "planner": s["planner"], "seed": s["seed"], "backend": s.get("backend"),
        "surface": round(s["final_coverage"]["surface"], 4),
        "volume": round(s["final_coverage"]["volume"], 4),
        "t50_s": s["t50_s"], "t80_s": s["t80_s"], "t95_s": s["t95_s"],
        "surface_150s": coverage_at(s["coverage"], 150.0),
        "surface_300s": coverage_at(s["coverage"], 300.0),
        # When exploration ended (FUEL's exploration time); older summaries lack it.
        "exploration_time_s": s.get("exploration_time_s"),
        "flight_time_s": s["flight_time_s"], "path_length_m": s["path_length_m"],
        "rounds": s["rounds"], "rounds_by_goal": s.get("rounds_by_goal", {}),
        "round_ms_mean": s["round_ms"]["mean"], "round_ms_max": s["round_ms"]["max"],
        "compute_ms": s.get("compute_ms", {}),
        # Routes flown on into the next without a stop (fly-through); older summaries lack it.
        "route_joins": s.get("route_joins"),
        "collisions": s["collisions"], "landed_home": s.get("landed_home"),
        "termination": s["termination"],
    }
    for k, v in list(r.items()):
        if isinstance(v, float) and k.endswith(("_s", "_m", "_mean", "_max")):
            r[k] = round(v, 1)
    r["compute_ms"] = {k: round(v, 1) for k, v in r["compute_ms"].items()}
    r.update(tags)
    return r


def summaries(paths):
    for p in map(pathlib.Path, paths):
        files = [p] if p.is_file() else sorted(set(p.glob("**/summary.json")) | set(p.glob("**/*-[0-9]*.json")))
        for f in files:
            try:
                s = json.loads(f.read_text())
            except (OSError, json.JSONDecodeError) as e:
                sys.exit(f"bench-rows: {f}: {e}")
            if isinstance(s, dict) and "final_coverage" in s:
                yield s


def bench_rows(paths, tags):
    """One row per run of `nbv bench --json` files, with the file's settings (device, box...)."""
    for f in map(pathlib.Path, paths):
        b = json.loads(f.read_text())
        settings = {k: v for k, v in b.items() if k != "runs"}
        for run in b["runs"]:
            print(json.dumps({"file": f.stem, **settings, **run, **tags}))


def load(files):
    return [json.loads(line) for f in files for line in pathlib.Path(f).read_text().splitlines() if line.strip()]


def ratios(planner, files):
    """Per world and seed: PLANNER's T95 over the best T95 of every other planner in the rows.

    A flight that never reached 95 % counts with its flight time, a lower bound of its T95: where
    the best baseline is such a flight the ratio is an upper bound, written "<"; where PLANNER
    itself did not reach 95 %, the ratio is a lower bound, written ">". The mean is over seeds."""
    by = {}
    for r in load(files):
        by.setdefault((r["world"], r["seed"]), {})[r["planner"]] = r
    t95 = lambda r: (r["t95_s"], False) if r["t95_s"] is not None else (r["flight_time_s"], True)
    print(f"| world | {planner} T95 s by seed | best other planner by seed | ratio by seed | mean ratio |")
    print("|---|---|---|---|---|")
    for world in sorted({w for w, _ in by}):
        cells, bests, rs = [], [], []
        for seed in sorted(s for w, s in by if w == world):
            flights = by[(world, seed)]
            if planner not in flights or len(flights) < 2:
                continue
            (own, own_cut) = t95(flights[planner])
            name, (best, best_cut) = min(((n, t95(r)) for n, r in flights.items() if n != planner), key=lambda x: x[1][0])
            rs.append(own / best)
            mark = ">" if own_cut else "<" if best_cut else ""
            cells.append(f"{'>' if own_cut else ''}{own:.0f}")
            bests.append(f"{name} {'>' if best_cut else ''}{best:.0f}")
            rs[-1] = (rs[-1], mark)
        if rs:
            mean = sum(r for r, _ in rs) / len(rs)
            print(f"| {world} | {', '.join(cells)} | {', '.join(bests)} | "
                  f"{', '.join(m + f'{r:.2f}' for r, m in rs)} | **{mean:.2f}** |")


def means(files):
    """Per world and planner (and variant, backend): the mean over seeds of what a table compares."""
    groups = {}
    for r in load(files):
        key = (r["world"], r["planner"] + (f" ({r['variant']})" if r.get("variant") else ""), r.get("backend") or "")
        groups.setdefault(key, []).append(r)
    avg = lambda v: sum(v) / len(v)
    print("| world | planner | backend | flights | reached 95 % | mean T95 s (reached) | mean explored s | "
          "mean surface % | mean path m | ms/round | collisions | landed home |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for (world, planner, backend), rows in sorted(groups.items()):
        t95 = [r["t95_s"] for r in rows if r["t95_s"] is not None]
        explored = [r["exploration_time_s"] for r in rows if r.get("exploration_time_s") is not None]
        fmt = lambda v: f"{avg(v):.0f}" if v else "-"
        print(f"| {world} | {planner} | {backend.split(' ')[0]} | {len(rows)} | {len(t95)} | {fmt(t95)} | {fmt(explored)} | "
              f"{100 * avg([r['surface'] for r in rows]):.1f} | {avg([r['path_length_m'] for r in rows]):.0f} | "
              f"{avg([r['round_ms_mean'] for r in rows]):.0f} | {sum(r['collisions'] for r in rows)} | "
              f"{sum(1 for r in rows if r.get('landed_home'))} |")


BASELINES = ("frontier", "nbvp")


def variants(files):
    """scripts/ablation.sh's tables from rows tagged variant=...: T95 by world and seed (a flight
    that did not reach 95 % counts with its flight time, marked >), the mean against the
    default variant's and, where baseline planners were flown, against the best baseline's of
    each seed; then rounds by goal and compute per round by stage, over every flight."""
    rows = load(files)
    names = list(dict.fromkeys(r.get("variant", r["planner"]) for r in rows))
    by = {(r.get("variant", r["planner"]), r["world"], r["seed"]): r for r in rows}
    t95 = lambda r: (r["t95_s"], "") if r["t95_s"] is not None else (r["flight_time_s"], ">")
    baselines = [n for n in names if n in BASELINES]
    print("| world | variant | T95 s by seed | mean T95 s | / default's | / best baseline's (mean by seed) |")
    print("|---|---|---|---|---|---|")
    for world in sorted({r["world"] for r in rows}):
        seeds = sorted({r["seed"] for r in rows if r["world"] == world})
        means = {}
        for n in names:
            got = [(s, t95(by[(n, world, s)])) for s in seeds if (n, world, s) in by]
            if not got:
                continue
            means[n] = sum(t for _, (t, _) in got) / len(got)
            ratios = []
            for s, (t, _) in got:
                best = [t95(by[(b, world, s)])[0] for b in baselines if (b, world, s) in by and b != n]
                if best:
                    ratios.append(t / min(best))
            vs_default = f"{means[n] / means['default']:.2f}" if "default" in means and n != "default" else ""
            vs_best = f"{sum(ratios) / len(ratios):.2f}" if ratios and n not in BASELINES else ""
            cells = ", ".join(f"{m}{t:.0f}" for _, (t, m) in got)
            print(f"| {world} | {n} | {cells} | {means[n]:.0f} | {vs_default} | {vs_best} |")
    stages = sorted({k for r in rows if r.get("variant", r["planner"]) not in BASELINES for k in r["compute_ms"]})
    goals = sorted({k for r in rows for k in r["rounds_by_goal"]})
    print()
    print("| variant | flights | rounds | " + " | ".join(f"rounds to {g} %" for g in goals) +
          " | round ms, mean | " + " | ".join(f"{k} ms" for k in stages) + " |")
    print("|---|" + "---|" * (3 + len(goals) + len(stages)))
    for n in names:
        mine = [r for r in rows if r.get("variant", r["planner"]) == n]
        rounds = sum(r["rounds"] for r in mine)
        share = [100 * sum(r["rounds_by_goal"].get(g, 0) for r in mine) / max(rounds, 1) for g in goals]
        mean_ms = sum(r["round_ms_mean"] * r["rounds"] for r in mine) / max(rounds, 1)
        per_stage = [sum(r["compute_ms"].get(k, 0.0) for r in mine) / max(rounds, 1) for k in stages]
        print(f"| {n} | {len(mine)} | {rounds} | " + " | ".join(f"{v:.0f}" for v in share) +
              f" | {mean_ms:.0f} | " + " | ".join(f"{v:.1f}" for v in per_stage) + " |")


def table(files):
    fmt = lambda v: "-" if v is None else f"{v:.0f}"
    print("| world | planner | seed | surface % | T50 s | T80 s | T95 s | explored s | flight s | path m | rounds | ms/round | collisions |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for f in files:
        for line in pathlib.Path(f).read_text().splitlines():
            r = json.loads(line)
            print(f"| {r['world']} | {r['planner']} | {r['seed']} | {100 * r['surface']:.1f} | {fmt(r['t50_s'])} | "
                  f"{fmt(r['t80_s'])} | {fmt(r['t95_s'])} | {fmt(r.get('exploration_time_s'))} | {fmt(r['flight_time_s'])} | {fmt(r['path_length_m'])} | "
                  f"{r['rounds']} | {fmt(r['round_ms_mean'])} | {r['collisions']} |")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--tag", action="append", default=[], help="K=V added to every row")
    ap.add_argument("--table", action="store_true", help="print the markdown table of JSONL files")
    ap.add_argument("--ratios", metavar="PLANNER", help="PLANNER's T95 against the best other planner's")
    ap.add_argument("--means", action="store_true", help="means over seeds by world and planner")
    ap.add_argument("--bench", action="store_true", help="rows of `nbv bench --json` files")
    ap.add_argument("--variants", action="store_true", help="scripts/ablation.sh's tables of JSONL files")
    ap.add_argument("paths", nargs="+")
    a = ap.parse_args()
    if a.table:
        return table(a.paths)
    if a.means:
        return means(a.paths)
    if a.ratios:
        return ratios(a.ratios, a.paths)
    if a.variants:
        return variants(a.paths)
    tags = dict(t.split("=", 1) for t in a.tag)
    if a.bench:
        return bench_rows(a.paths, tags)
    for s in summaries(a.paths):
        print(json.dumps(row(s, tags), sort_keys=False))


if __name__ == "__main__":
    main()
