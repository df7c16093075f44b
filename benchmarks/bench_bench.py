"""Speed of ``windcam bench`` (issue #13): the tiny size end to end against its budget
(5 minutes on 2 cores), a rerun with nothing changed (every stage cached) against the
first run, and the per-stage breakdown.

    python benchmarks/bench_bench.py [--size tiny] [--config bench.yaml]

``--config`` replaces values of the preset (as ``windcam bench --config``; the smoke test
shrinks ``tiny`` further with it).
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from _util import machine
from windcam.bench import load_bench_config, run_bench

BUDGET_S = {"tiny": 300.0, "cpu": 3 * 3600.0}


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--size", default="tiny", choices=list(BUDGET_S))
    ap.add_argument("--config", type=Path, default=None, help="YAML replacing values of the preset")
    args = ap.parse_args(argv)
    print(f"machine: {machine()}")
    cfg = load_bench_config(args.size, args.config)
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        first = run_bench(cfg, Path(tmp) / "run", size=args.size)
        full = time.perf_counter() - t0
        t0 = time.perf_counter()
        again = run_bench(cfg, Path(tmp) / "run", size=args.size)
        cached = time.perf_counter() - t0
    assert all(r.status == "cached" for r in again)
    print(f"{args.size}: {full:.1f} s end to end = {full / BUDGET_S[args.size]:.2f} of the "
          f"{BUDGET_S[args.size]:.0f} s budget; rerun with every stage cached {cached:.2f} s "
          f"({cached / full:.3f} of the first run)")
    print("| stage | seconds | share |\n| --- | --- | --- |")
    for r in sorted(first, key=lambda r: -r.seconds):
        print(f"| {r.name} | {r.seconds:.1f} | {r.seconds / full:.0%} |")


if __name__ == "__main__":
    main()
