"""Time ``kcdesign design --example NAME`` per stage and end to end, each run a fresh process.

Run from the repository root: ``python benchmarks/bench_design.py [--repeat 3] [--example
NAME]``. Each run is a new interpreter (the imports are part of what a user waits for); the
numba cache of the layout kernel is warmed by one untimed run first. Reported per example:

- *imports*: ``import kcdesign.cli`` and the design command's modules, before any work;
- one column per stage of :func:`kcdesign.pipeline.run_design` (its ``stage_seconds``);
- *report*: building report.html (and its figures);
- stages run in a forked child beside guideline one (:mod:`kcdesign.pipeline.concurrent`:
  stability, the least sensitive layout of *accuracy*) give their wall seconds as timed in the
  child, and their CPU seconds in the row *forked stages*; the parent's CPU column of those
  stages is only what the parent spent on them;
- *write*: everything else :func:`~kcdesign.pipeline.write_design` does (result.json,
  contacts.csv, fixture.glb, spec.toml);
- *wall*: the whole process, from the outside (``kcdesign design --example NAME -o TMP
  --quiet``), and *RSS*: its peak resident memory.

The best of ``--repeat`` runs is given per column, as wall and as CPU seconds (user + system
of the process; on a shared machine the CPU column moves far less with the load than the wall
column, so a before/after on a contended machine compares CPU). Note the machine load.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ("wafer-die", "l-bracket", "hex-holder")

#: Runs inside the child process: per-stage timings as one JSON line on stdout.
_CHILD = r"""
import json, sys, time
t0, c0 = time.perf_counter(), time.process_time()
import kcdesign.cli  # noqa: F401  (what `kcdesign` imports before any work)
try:  # as the program does (kcdesign.cli.main): cascadio only when a STEP file is read
    from kcdesign import deferred
    deferred.defer("cascadio")
except ImportError:  # a tree from before kcdesign.deferred (--src)
    deferred = None
if hasattr(deferred, "defer_unused"):  # and what a run never uses (older --src trees: not)
    deferred.defer_unused()
from kcdesign.cli import design as _cli_design  # noqa: F401
try:
    from kcdesign.pipeline import run_design, write_design, build_report
except ImportError:
    from kcdesign.design import run_design, write_design, build_report
from kcdesign.spec import load_example
t_imports, cpu = time.perf_counter() - t0, {"imports": time.process_time() - c0}
spec = load_example(sys.argv[1])
last = [time.process_time()]
def _cpu(stage, seconds):  # CPU seconds of this process per stage (both threads of the search)
    now = time.process_time()
    cpu[stage] = now - last[0]
    last[0] = now
result = run_design(spec, progress=_cpu)
t1, c1 = time.perf_counter(), time.process_time()
build_report(result)
t_report, cpu["report"] = time.perf_counter() - t1, time.process_time() - c1
t2, c2 = time.perf_counter(), time.process_time()
write_design(result, sys.argv[2])
t_write_all = time.perf_counter() - t2
cpu["write"] = max(time.process_time() - c2 - cpu["report"], 0.0)
out = {"imports": t_imports, **result.stage_seconds, "report": t_report,
       "write": max(t_write_all - t_report, 0.0)}
import resource  # stages forked beside guideline one (kcdesign.pipeline.concurrent): their CPU
forked = resource.getrusage(resource.RUSAGE_CHILDREN)
out["forked stages (CPU only)"] = 0.0
cpu["forked stages (CPU only)"] = forked.ru_utime + forked.ru_stime
print(json.dumps({"wall": out, "cpu": cpu}))
"""


#: The source tree to time (``--src``: e.g. an exported older commit for a before/after).
SRC = [ROOT / "src"]


def _env() -> dict[str, str]:
    return {**os.environ, "PYTHONPATH": str(SRC[0])}


def run_stages(example: str) -> dict[str, dict[str, float]]:
    """Per-stage wall and CPU seconds of one run in a fresh process."""
    with tempfile.TemporaryDirectory() as tmp:
        proc = subprocess.run(
            [sys.executable, "-c", _CHILD, example, str(Path(tmp) / "out")],
            check=True,
            env=_env(),
            capture_output=True,
            text=True,
        )
    return json.loads(proc.stdout.strip().splitlines()[-1])


def run_wall(example: str) -> tuple[float, float, float]:
    """Wall seconds, peak RSS (MB) and CPU seconds of ``kcdesign design --example NAME``."""
    with tempfile.TemporaryDirectory() as tmp:
        cmd = [sys.executable, "-m", "kcdesign", "design", "--example", example]
        cmd += ["-o", str(Path(tmp) / "out"), "--quiet"]
        # peak RSS of this one child: run it under a wrapper that reports its own children
        wrapper = (
            "import resource, subprocess, sys, time; t = time.perf_counter(); "
            "subprocess.run(sys.argv[1:], check=True, stdout=subprocess.DEVNULL); "
            "w = time.perf_counter() - t; "
            "u = resource.getrusage(resource.RUSAGE_CHILDREN); "
            "print(w, u.ru_maxrss, u.ru_utime + u.ru_stime)"
        )
        proc = subprocess.run(
            [sys.executable, "-c", wrapper, *cmd],
            check=True,
            env=_env(),
            capture_output=True,
            text=True,
        )
    wall, rss_kb, cpu = proc.stdout.split()
    return float(wall), float(rss_kb) / 1024, float(cpu)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--example", action="append", choices=EXAMPLES)
    parser.add_argument("--src", type=Path, help="source folder to time (default: ./src)")
    args = parser.parse_args()
    if args.src:
        SRC[0] = args.src.resolve()
    examples = args.example or EXAMPLES
    print(f"load: {' '.join(f'{x:.2f}' for x in os.getloadavg())} (1, 5, 15 min)")
    for example in examples:
        run_wall(example)  # warm the numba cache and the file cache
        stages = [run_stages(example) for _ in range(args.repeat)]
        walls = [run_wall(example) for _ in range(args.repeat)]
        best = {k: min(s["wall"][k] for s in stages) for k in stages[0]["wall"]}
        cpu = {k: min(s["cpu"].get(k, float("nan")) for s in stages) for k in best}
        print(
            f"\n{example}: wall {min(w for w, _, _ in walls):.2f} s, CPU "
            f"{min(c for _, _, c in walls):.2f} s (best of {args.repeat}), "
            f"peak RSS {min(r for _, r, _ in walls):.0f} MB"
        )
        print(f"  {'stage':<30} {'wall':>7}   {'CPU':>7}")
        for k, v in best.items():
            print(f"  {k:<30} {v:6.3f} s {cpu[k]:6.3f} s")
    print(f"\nload: {' '.join(f'{x:.2f}' for x in os.getloadavg())} (1, 5, 15 min)")


if __name__ == "__main__":
    main()
