#!/usr/bin/env python3
"""Times `solve_stack` (one or two builds) and DAQP's hierarchical mode side
by side on paper-shaped stacks, alternating the runs, and prints a Markdown
table.

    python3 -m venv /tmp/venv-daqp && /tmp/venv-daqp/bin/pip install daqp numpy
    cargo build --release --example solve_stack
    /tmp/venv-daqp/bin/python scripts/stack_vs_daqp.py \\
        --new target/release/examples/solve_stack [--old OLD/solve_stack] \\
        [--shapes 17,10 17,50 35,100] [--seeds 1 2 3] [--limit 0.05] [--repeat 300] [--rounds 3]

Each stack is written once by `--new` (`solve_stack --shaped N,M,SEED,LIMIT
--write FILE`); every program then solves that file. A program's figure is
the median over `--rounds` rounds of its median over `--repeat` cold solves
(`solve_stack --repeat`; `scripts/daqp_compare.py` for DAQP, its Python
call overhead included). `ratio` is the new build's time over DAQP's.
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))


def run_solve_stack(binary, problem, repeat):
    out = subprocess.run([binary, problem, "--repeat", str(repeat)], capture_output=True, text=True, check=True)
    d = json.loads(out.stdout)
    return d["timing"]["median_us"], d


def run_daqp(problem, repeat):
    out = subprocess.run(
        [sys.executable, os.path.join(HERE, "daqp_compare.py"), problem, "--repeat", str(repeat)],
        capture_output=True,
        text=True,
        check=True,
    )
    d = json.loads(out.stdout)
    return d["median_us"], d


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--new", required=True)
    ap.add_argument("--old")
    ap.add_argument("--shapes", nargs="+", default=["17,10", "17,50", "17,200", "35,100", "35,500", "70,1000"])
    ap.add_argument("--seeds", nargs="+", type=int, default=[1])
    ap.add_argument("--limit", type=float, default=0.05)
    ap.add_argument("--repeat", type=int, default=300)
    ap.add_argument("--rounds", type=int, default=3)
    args = ap.parse_args()
    tmp = tempfile.mkdtemp()
    head = "| n | m | seed | iterations (new) |" + (" old |" if args.old else "") + " new | DAQP-h | new / DAQP-h |"
    print(head)
    print("|" + "---|" * (head.count("|") - 1))
    for shape in args.shapes:
        n, m = (int(v) for v in shape.split(","))
        for seed in args.seeds:
            problem = os.path.join(tmp, f"p_{n}_{m}_{seed}.json")
            subprocess.run(
                [args.new, "--shaped", f"{n},{m},{seed},{args.limit}", "--write", problem],
                capture_output=True,
                check=True,
            )
            times = {"old": [], "new": [], "daqp": []}
            iterations = None
            for _ in range(args.rounds):
                if args.old:
                    times["old"].append(run_solve_stack(args.old, problem, args.repeat)[0])
                t, d = run_solve_stack(args.new, problem, args.repeat)
                times["new"].append(t)
                iterations = sum(level["iterations"] for level in d["levels"])
                times["daqp"].append(run_daqp(problem, args.repeat)[0])
            med = {k: statistics.median(v) for k, v in times.items() if v}
            row = f"| {n} | {m} | {seed} | {iterations} |"
            if args.old:
                row += f" {med['old']:.0f} µs |"
            row += f" {med['new']:.0f} µs | {med['daqp']:.0f} µs | {med['new'] / med['daqp']:.2f} |"
            print(row, flush=True)


if __name__ == "__main__":
    main()
