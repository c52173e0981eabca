#!/usr/bin/env python3
"""Markdown tables of windaxis against the NESC check-case references, for VALIDATION.md.

Runs `windaxis check-case SCENARIO --json` for each scenario given (default: every
scenarios/nesc/*.toml) and prints, per case, each judged variable with our max |difference|
from each consensus reference, the references' spread, the tolerance, ours/tolerance and,
where the spread is above the floor (so it is the bar), ours/spread.

    cargo build --release
    python3 tools/nesc_tables.py [--windaxis target/release/windaxis] [SCENARIO ...]
"""
import argparse
import glob
import json
import subprocess
import sys


def fmt(x):
    return "—" if x is None else f"{x:.3g}"


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--windaxis", default="target/release/windaxis")
    p.add_argument("scenarios", nargs="*")
    a = p.parse_args()
    scenarios = a.scenarios or sorted(glob.glob("scenarios/nesc/*.toml"))
    failed = False
    for s in scenarios:
        out = subprocess.run([a.windaxis, "check-case", s, "--json"], capture_output=True, text=True)
        if out.returncode == 2 or not out.stdout.strip():
            sys.stderr.write(out.stderr)
            sys.exit(2)
        j = json.loads(out.stdout)
        failed |= not j["passed"]
        refs = [r["label"] for r in j["report"]["references"] if r["consensus"]]
        print(f"#### {j['name']} — {'pass' if j['passed'] else 'FAIL'}\n")
        print(f"`windaxis check-case {s}`\n")
        print("| variable | " + " | ".join(f"ours − {r}" for r in refs) + " | spread | tolerance | max ours / tolerance | max ours / spread, where spread > floor |")
        print("|---|" + "---|" * len(refs) + "---|---|---|---|")
        for v in j["report"]["variables"]:
            by = {r["label"]: r["max_abs_diff"] for r in v["per_reference"]}
            spread = v["spread"]["max_abs_diff"] if v["spread"] else None
            worst = max((by[r] for r in refs if by.get(r) is not None), default=None)
            of_tolerance = worst / v["tolerance"] if worst is not None and v["tolerance"] > 0 else None
            strict = worst / spread if spread and spread > v["floor"] and worst is not None else None
            cells = " | ".join(fmt(by.get(r)) for r in refs)
            print(f"| {v['name']} | {cells} | {fmt(spread)} | {fmt(v['tolerance'])} | {fmt(of_tolerance)} | {fmt(strict)} |")
        print()
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
