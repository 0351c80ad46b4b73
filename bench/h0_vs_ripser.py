#!/usr/bin/env python3
"""H0 persistence time vs N: phim's (Prim below 1,500 points, k-d tree Borůvka above)
beside ripser (PyPI) on the same points, in one run.

    pip install ripser numpy
    cargo build --release -p phim
    python3 bench/h0_vs_ripser.py [--max-ripser 10000]

Points are uniform in the unit square (numpy seed 0). phim's time is the computation
alone (measured inside the binary, file reading excluded); ripser's is its Python call.
Both give the same deaths: the largest difference is printed (ripser computes in float32).
"""
import argparse, json, subprocess, sys, tempfile, time, os

import numpy as np

parser = argparse.ArgumentParser()
parser.add_argument("--phim", default="target/release/phim")
parser.add_argument("--max-ripser", type=int, default=10000)
parser.add_argument("--sizes", default="100,1000,3000,10000,100000,1000000")
args = parser.parse_args()

try:
    from ripser import ripser
except ImportError:
    ripser = None
    print("ripser not installed: phim only", file=sys.stderr)

rng = np.random.default_rng(0)
print("| N | phim (ms) | ripser (ms) | max |death difference| |")
print("|---|---|---|---|")
for n in [int(s) for s in args.sizes.split(",")]:
    pts = rng.random((n, 2))
    with tempfile.NamedTemporaryFile("w", suffix=".txt", delete=False) as f:
        np.savetxt(f, pts, fmt="%.17g")
        name = f.name
    out = subprocess.run([args.phim, "h0", name, "--json"], capture_output=True, text=True, check=True)
    os.unlink(name)
    ours = json.loads(out.stdout)
    theirs_ms, diff = "–", "–"
    if ripser is not None and n <= args.max_ripser:
        t = time.perf_counter()
        dgm = ripser(pts, maxdim=0)["dgms"][0]
        theirs_ms = f"{(time.perf_counter() - t) * 1e3:.1f}"
        finite = np.sort(dgm[np.isfinite(dgm[:, 1]), 1])
        mine = np.sort(np.array(ours["deaths"]))
        diff = f"{np.max(np.abs(finite - mine)):.1e}" if len(finite) == len(mine) else f"count {len(finite)} vs {len(mine)}"
    print(f"| {n} | {ours['seconds'] * 1e3:.1f} | {theirs_ms} | {diff} |", flush=True)
