#!/usr/bin/env python3
"""Times DAQP's hierarchical mode on stacks written by `solve_stack --write`.

    python3 -m venv /tmp/venv-daqp && /tmp/venv-daqp/bin/pip install daqp numpy
    cargo build --release --example solve_stack
    target/release/examples/solve_stack --shaped 17,50,1,0.05 --write /tmp/p.json > /tmp/ts.json
    /tmp/venv-daqp/bin/python scripts/daqp_compare.py /tmp/p.json [--repeat 300] [--answer /tmp/ts.json]

Every level's rows go to one `daqp.solve` call, levels separated by
`break_points` (DAQP's hierarchical mode: each level's rows are soft, their
violations minimised in priority order, then the norm of x). The time is
the wall time of the whole Python call, its overhead included (about
4.5 µs), median over `--repeat` calls; one line of JSON is printed. With
`--answer`, the answer of `solve_stack` (its JSON output) is compared:
the largest difference in q̇ and in each level's slack norm.
"""

import argparse
import json
import time

import numpy as np
import daqp


def load(path):
    with open(path) as f:
        p = json.load(f)
    n = p["n"]
    rows, lo, hi, breaks, count = [], [], [], [], 0
    for level in p["levels"]:
        for r in level["rows"]:
            w = np.sqrt(r.get("weight") or 1.0)
            rows.append(np.asarray(r["a"], dtype=float) * w)
            lo.append(-np.inf if r["lo"] is None else r["lo"] * w)
            hi.append(np.inf if r["hi"] is None else r["hi"] * w)
            count += 1
        breaks.append(count)
    a = np.ascontiguousarray(np.array(rows).reshape(count, n))
    return p, a, np.array(lo), np.array(hi), np.array(breaks, dtype=np.int32)


def slack_norms(p, x):
    out = []
    for level in p["levels"]:
        s = 0.0
        for r in level["rows"]:
            w = np.sqrt(r.get("weight") or 1.0)
            v = float(np.dot(r["a"], x)) * w
            lo = -np.inf if r["lo"] is None else r["lo"] * w
            hi = np.inf if r["hi"] is None else r["hi"] * w
            s += max(lo - v, 0.0, v - hi) ** 2
        out.append(np.sqrt(s))
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("problem")
    ap.add_argument("--repeat", type=int, default=300)
    ap.add_argument("--answer")
    args = ap.parse_args()
    p, a, lo, hi, breaks = load(args.problem)
    sense = np.zeros(len(lo), dtype=np.int32)

    def solve():
        return daqp.solve(None, None, a, hi, lo, sense, break_points=breaks)

    x, _, exitflag, info = solve()
    times = []
    for _ in range(args.repeat):
        t0 = time.perf_counter()
        solve()
        times.append((time.perf_counter() - t0) * 1e6)
    times.sort()
    out = {
        "n": p["n"],
        "rows": [len(level["rows"]) for level in p["levels"]],
        "exitflag": int(exitflag),
        "iterations": int(info["iterations"]),
        "median_us": times[len(times) // 2],
        "p99_us": times[min(len(times) - 1, int(round(0.99 * (len(times) - 1))))],
        "slack_norms": slack_norms(p, x),
    }
    if args.answer:
        with open(args.answer) as f:
            ts = json.load(f)
        out["qdot_difference"] = float(np.max(np.abs(np.asarray(ts["qdot"]) - x)))
        out["slack_difference"] = float(
            max(abs(l["slack_norm"] - s) for l, s in zip(ts["levels"], out["slack_norms"]))
        )
    print(json.dumps(out))


if __name__ == "__main__":
    main()
