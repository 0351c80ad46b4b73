#!/usr/bin/env python3
"""Planning success and time against the obstacle count: the table and the plot.

Reads the results.csv of one `phim bench` run per obstacle count, each in its own
directory, and prints a markdown table (per count: scenes, planned, mean actions,
planning time median / mean / max) and writes an SVG of success and median time.
Standard library only.

    for k in 8 16 32 64; do
      target/release/phim bench --random 10 --obstacles $k --seed 1 --methods phim --trials 1 --out target/density/k$k
    done
    python3 bench/density.py target/density/k8 target/density/k16 target/density/k32 target/density/k64 --svg density.svg
"""

import csv
import math
import re
import statistics
import sys
from pathlib import Path


def rows_of(directory):
    """Per scene (the first trial of each), its obstacle count, planned, time, actions."""
    path = Path(directory) / "results.csv"
    if not path.is_file():
        sys.exit(f"{path}: no results.csv (run `phim bench ... --out {directory}` first)")
    seen = {}
    with path.open() as f:
        for row in csv.DictReader(f):
            if row["scene"] in seen:
                continue
            m = re.match(r"random(\d+)", row["scene"])
            if not m:
                sys.exit(f"{path}: scene {row['scene']!r} is not a generated one (randomK-NNN)")
            seen[row["scene"]] = (
                int(m.group(1)),
                row["planning_success"] == "true",
                float(row["planning_time_s"]),
                int(row["actions"]) if row["actions"] else 0,
            )
    return list(seen.values())


def summary(rows):
    counts = {r[0] for r in rows}
    if len(counts) != 1:
        sys.exit(f"one obstacle count per directory, found {sorted(counts)}")
    times = [r[2] for r in rows]
    planned = [r for r in rows if r[1]]
    return {
        "obstacles": counts.pop(),
        "scenes": len(rows),
        "planned": len(planned),
        "actions": statistics.mean(r[3] for r in planned) if planned else float("nan"),
        "median": statistics.median(times),
        "mean": statistics.mean(times),
        "max": max(times),
    }


def svg(stats, path):
    """Two panels side by side: planned (%) and median planning time (s, log) per count."""
    w, h, left, top, gap = 300, 220, 60, 40, 90
    xs = [s["obstacles"] for s in stats]
    lx = [math.log2(x) for x in xs]
    x_of = lambda v: left + (math.log2(v) - min(lx)) / max(max(lx) - min(lx), 1e-9) * w
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{2 * (left + w) + gap + 30}" height="{top + h + 60}" '
           'font-family="sans-serif" font-size="12">', '<rect width="100%" height="100%" fill="white"/>']
    times = [s["median"] for s in stats] + [s["max"] for s in stats]
    t_lo = math.floor(math.log10(max(min(times), 1e-3)))
    t_hi = math.ceil(math.log10(max(times)))
    t_hi = max(t_hi, t_lo + 1)
    panels = [
        ("planned (%)", lambda s: 100.0 * s["planned"] / s["scenes"], lambda v: v / 100.0, [0, 25, 50, 75, 100], str),
        ("planning time (s): median, max dotted", lambda s: s["median"],
         lambda v: (math.log10(max(v, 10 ** t_lo)) - t_lo) / (t_hi - t_lo),
         [10 ** e for e in range(t_lo, t_hi + 1)], lambda v: f"{v:g}"),
    ]
    for p, (title, value, frac, ticks, label) in enumerate(panels):
        ox = p * (left + w + gap)
        y_of = lambda v: top + h - frac(v) * h
        out.append(f'<text x="{ox + left}" y="24" font-size="14">{title}</text>')
        for t in ticks:
            y = y_of(t)
            out.append(f'<line x1="{ox + left}" y1="{y:.1f}" x2="{ox + left + w}" y2="{y:.1f}" stroke="#ddd"/>')
            out.append(f'<text x="{ox + left - 6}" y="{y + 4:.1f}" text-anchor="end">{label(t)}</text>')
        for x in xs:
            out.append(f'<text x="{ox + x_of(x):.1f}" y="{top + h + 18}" text-anchor="middle">{x}</text>')
        out.append(f'<text x="{ox + left + w / 2}" y="{top + h + 40}" text-anchor="middle">obstacles</text>')
        pts = " ".join(f"{ox + x_of(s['obstacles']):.1f},{y_of(value(s)):.1f}" for s in stats)
        out.append(f'<polyline points="{pts}" fill="none" stroke="#1f77b4" stroke-width="2"/>')
        for s in stats:
            out.append(f'<circle cx="{ox + x_of(s["obstacles"]):.1f}" cy="{y_of(value(s)):.1f}" r="3.5" fill="#1f77b4">'
                       f'<title>{s["obstacles"]} obstacles: {value(s):.3g}</title></circle>')
        if p == 1:
            pts = " ".join(f"{ox + x_of(s['obstacles']):.1f},{y_of(s['max']):.1f}" for s in stats)
            out.append(f'<polyline points="{pts}" fill="none" stroke="#1f77b4" stroke-dasharray="3 3"/>')
    out.append("</svg>")
    Path(path).write_text("\n".join(out) + "\n")


def main(argv):
    if "--svg" in argv:
        i = argv.index("--svg")
        if i + 1 >= len(argv):
            sys.exit("--svg needs a file")
        picture, argv = argv[i + 1], argv[:i] + argv[i + 2:]
    else:
        picture = None
    if not argv:
        sys.exit(__doc__)
    stats = sorted((summary(rows_of(d)) for d in argv), key=lambda s: s["obstacles"])
    print("| obstacles | scenes | planned | mean actions | planning time median / mean / max (s) |")
    print("|---|---|---|---|---|")
    for s in stats:
        print(f"| {s['obstacles']} | {s['scenes']} | {s['planned']} ({100 * s['planned'] / s['scenes']:.0f} %) | "
              f"{s['actions']:.2f} | {s['median']:.2f} / {s['mean']:.2f} / {s['max']:.2f} |")
    if picture:
        svg(stats, picture)
        print(f"wrote {picture}")


if __name__ == "__main__":
    main(sys.argv[1:])
