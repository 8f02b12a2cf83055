"""CPU seconds of named functions inside one fresh-process wafer-die design run.

Usage: ``PYTHONPATH=src python benchmarks/bench_pieces.py [--example NAME]``; alternate it with
``PYTHONPATH=<other tree>/src`` to compare two trees (the machine is shared: compare CPU
seconds, run each tree a few times). Each function is wrapped wherever a module binds it (so
``from x import f`` sites are timed too) and its ``time.process_time`` is summed over its calls;
nested functions are timed inside their callers. Prints one JSON object: name → [CPU s, calls].
A function a tree does not have is skipped. With the forked post-layout stages, ``run_design``
is the parent's CPU only.
"""

from __future__ import annotations

import argparse
import collections
import importlib
import json
import sys
import time

TARGETS = (
    ("kcdesign.layout.refine", "refine_search"),
    ("kcdesign.layout.refine", "_slsqp"),
    ("kcdesign.pipeline.stages", "guideline_one_stage"),
    ("kcdesign.suspension.slip", "_with_stress_bound"),
    ("kcdesign.contact._cerruti_kernel", "tangential_tensors"),
    ("kcdesign.placement.analysis", "_search_best"),
    ("kcdesign.placement.analysis", "analyse_placement"),
    ("kcdesign.contact.traction", "sliding_contact_stress"),
    ("kcdesign.seating.stage", "study_contact_physics"),
)


def _wrap(totals, counts, name, orig):
    def timed(*args, **kwargs):
        start = time.process_time()
        try:
            return orig(*args, **kwargs)
        finally:
            totals[name] += time.process_time() - start
            counts[name] += 1

    return timed


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--example", default="wafer-die")
    args = parser.parse_args()
    from kcdesign.pipeline import run_design
    from kcdesign.spec import load_example

    totals: dict[str, float] = collections.defaultdict(float)
    counts: collections.Counter[str] = collections.Counter()
    for module_name, name in TARGETS:
        orig = getattr(importlib.import_module(module_name), name, None)
        if orig is None:
            continue
        timed = _wrap(totals, counts, name, orig)
        for module in list(sys.modules.values()):
            if module is not None and getattr(module, name, None) is orig:
                setattr(module, name, timed)
    start = time.process_time()
    run_design(load_example(args.example))
    totals["run_design"] = time.process_time() - start
    print(json.dumps({k: [round(v, 4), counts[k]] for k, v in totals.items()}))


if __name__ == "__main__":
    main()
