"""A sweep of 200 speeds from Python against the command line (issue target: within 10 %).

    python python/bench/sweep_200.py [--repeat 5]

TR06 on the Emsland concrete guideway, coupled and uncoupled, 100-500 km/h in 200 steps
(400 steady states), the report written to disk in both. Prints the median wall times of
`maglev-design run` (one process each, so it includes the process start) and of
`load(...).run().write_report(...)` in this interpreter, and their ratio.
"""

import argparse
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import maglev_design as md

ROOT = Path(__file__).resolve().parents[2]


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--bin", default=str(ROOT / "target" / "release" / "maglev-design"))
    args = ap.parse_args()
    text = (ROOT / "problems" / "tr06_emsland_concrete.toml").read_text()
    text = text.replace(
        "sweep = { kmh_from = 50.0, kmh_to = 500.0, points = 46 }",
        "sweep = { kmh_from = 100.0, kmh_to = 500.0, points = 200 }",
    )
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "sweep_200.toml"
        path.write_text(text)
        cli, py, compute = [], [], []
        for i in range(args.repeat + 1):  # the first of each is a warm-up
            t = time.perf_counter()
            subprocess.run(
                [args.bin, "run", str(path), "--out", f"{tmp}/cli{i}", "--quiet"], check=True
            )
            cli.append(time.perf_counter() - t)
            t = time.perf_counter()
            result = md.load(path).run()
            t1 = time.perf_counter()
            result.write_report(f"{tmp}/py{i}")
            py.append(time.perf_counter() - t)
            compute.append(t1 - t)
        assert len(result.cases) == 400
        c, p, r = (statistics.median(x[1:]) for x in (cli, py, compute))
        print(f"cli (process, run + write):       {c * 1e3:8.1f} ms")
        print(f"python load + run + write_report: {p * 1e3:8.1f} ms  ({p / c:.3f} of the CLI)")
        print(f"python load + run alone:          {r * 1e3:8.1f} ms")
        return 0 if p <= 1.10 * c else 1


if __name__ == "__main__":
    sys.exit(main())
