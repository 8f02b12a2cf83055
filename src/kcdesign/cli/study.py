"""``kcdesign study``: many design runs over a grid of spec values, on Dask."""

from __future__ import annotations

import argparse
import sys
import time

from kcdesign.cli._common import emit_json
from kcdesign.errors import InputError


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "study",
        help="run a design for every combination of varied spec values (on Dask)",
        description="Vary spec keys (--vary KEY=SPEC, or the spec's [study] table) and run one "
        "complete design per variant on a local Dask cluster or a given scheduler. Each "
        "finished variant is written to OUTDIR/variants/<id>/ at once; the study table is "
        "study.csv and study.parquet, the figures study.html.",
    )
    p.add_argument("spec", nargs="?", help="design spec, TOML (may hold a [study] table)")
    p.add_argument("--example", metavar="NAME", help="a built-in study (see --list-examples)")
    p.add_argument("--list-examples", action="store_true", help="list the built-in studies")
    p.add_argument(
        "--vary",
        action="append",
        default=[],
        metavar="KEY=SPEC",
        help="a spec key and its values: start:stop:count, log:start:stop:count or a,b,c "
        "(repeat for a grid); replaces the spec's [study] vary",
    )
    p.add_argument("--zip", action="store_true", help="pair the --vary lists instead of a grid")
    p.add_argument("-o", "--output", metavar="OUTDIR", help="study folder")
    p.add_argument(
        "--scheduler", metavar="ADDRESS", help="a running Dask scheduler, tcp://host:port"
    )
    p.add_argument(
        "--workers", type=int, metavar="N", help="local worker processes (default: one per core)"
    )
    p.add_argument(
        "--timeout",
        type=float,
        default=10.0,
        metavar="S",
        help="seconds to wait for --scheduler (default 10)",
    )
    p.add_argument("--resume", action="store_true", help="run only the unfinished variants")
    p.add_argument("--force", action="store_true", help="replace a non-empty OUTDIR")
    p.add_argument(
        "--no-reports",
        action="store_true",
        help="write result.json and spec.toml per variant, not the whole report (faster)",
    )
    p.add_argument("--quiet", action="store_true", help="no progress messages")
    p.add_argument("--json", action="store_true", help="print the study summary as JSON")
    p.set_defaults(func=run)


def _example_lines(study_examples) -> str:
    """One line per built-in study: its name, title and how many variants of which keys."""
    from kcdesign.study import plan_study
    from kcdesign.study._pipeline import SPEC_SCHEMA
    from kcdesign.study.grid import parse_study_table

    names = study_examples.list_study_examples()
    width = max(map(len, names))
    lines = []
    for name in names:
        base = study_examples.load_study_example(name)
        varies, zip_ = parse_study_table(base.study, SPEC_SCHEMA, origin=name)
        n = len(plan_study(base, varies, zip_=zip_).variants)
        keys = ", ".join(v.key for v in varies)
        title = base.raw.get("title") or name
        lines.append(f"{name:<{width}}  {title}; {n} variants of {keys}")
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    from kcdesign.study import Cluster, StudyHooks, plan_study, run_study
    from kcdesign.study import examples as study_examples
    from kcdesign.study._pipeline import SPEC_SCHEMA, read_base_spec
    from kcdesign.study.grid import parse_study_table, parse_vary

    if args.list_examples:
        print(_example_lines(study_examples))
        return 0
    if bool(args.spec) == bool(args.example):
        raise InputError(
            "give a spec file or --example NAME (not both); --list-examples lists them"
        )
    if not args.output:
        raise InputError("-o OUTDIR is required: the folder to write the study into")
    from kcdesign.outdir import check_target

    # the path checked before the cluster starts (a bad -o was an internal error after it);
    # a non-empty folder is the study's own check (it names --resume and --force)
    check_target(args.output, folder=True, force=True)
    if args.workers is not None and args.workers < 1:
        raise InputError(f"--workers must be at least 1, got {args.workers}")
    if args.timeout is not None and not args.timeout > 0:
        raise InputError(f"--timeout must be positive, got {args.timeout}")
    if args.scheduler and args.workers is not None:
        raise InputError("--workers is for the local cluster; a --scheduler has its own workers")
    base = (
        study_examples.load_study_example(args.example)
        if args.example
        else read_base_spec(args.spec)
    )
    varies, zip_ = parse_study_table(base.study, SPEC_SCHEMA, origin=base.origin)
    if args.vary:
        varies = [parse_vary(v, SPEC_SCHEMA) for v in args.vary]
        zip_ = args.zip
    elif args.zip:
        zip_ = True
    if not varies:
        raise InputError(
            "nothing varies: give --vary KEY=SPEC (e.g. part.mass_kg=log:0.01:0.4:6) or a "
            "[study] table with vary = [...]"
        )
    plan = plan_study(base, varies, zip_=zip_)
    quiet = args.quiet or args.json
    if not quiet:
        print(
            f"kcdesign study: {len(plan.variants)} variants of {plan.title or 'the spec'}",
            file=sys.stderr,
        )

    progress = StudyProgress(sys.stderr, quiet=quiet)
    try:
        result = run_study(
            plan,
            args.output,
            cluster=Cluster(args.scheduler, workers=args.workers, timeout_s=args.timeout),
            resume=args.resume,
            force=args.force,
            reports=not args.no_reports,
            hooks=StudyHooks(on_variant=progress.variant, on_connect=progress.connected),
        )
    finally:  # end the line in place before any message
        progress.close()
    if args.json:
        emit_json(result.to_dict())
    elif not quiet:
        print(
            f"wrote {result.outdir}/study.html, study.csv and study.parquet: {result.ran} "
            f"variants run, {result.skipped} already done, {result.failed} without a design, "
            f"in {result.seconds:.1f} s; stages 1–2 (part, candidates) computed "
            f"{result.geometries} time{'s' if result.geometries != 1 else ''}",
            file=sys.stderr,
        )
    return 0


class StudyProgress:
    """The study's progress on ``stream``: one line updated in place on a terminal
    (``k/N variants, f failed, about s left``), else one line per finished variant.

    ``connected(link)`` prints the Dask dashboard's link (or how to get one) and starts the
    clock; ``variant(row, done, total)`` is the ``on_variant`` of
    :func:`~kcdesign.study.run_study`'s :class:`~kcdesign.study.StudyHooks`; ``close()`` ends the
    line in place.
    """

    def __init__(self, stream, *, quiet: bool = False, tty: bool | None = None):
        self.stream = stream
        self.quiet = quiet
        self.tty = stream.isatty() if tty is None else tty
        self.t0 = time.perf_counter()
        self.ran = 0
        self.failed = 0
        self.width = 0  # of the line in place

    def connected(self, link: str) -> None:
        self.t0 = time.perf_counter()
        if self.quiet:
            return
        import importlib.util

        # without bokeh the scheduler serves the dashboard's pages but not its plots
        need = " (its plots need bokeh: pip install bokeh)"
        need = need if importlib.util.find_spec("bokeh") is None else ""
        if link:
            print(f"  Dask dashboard: {link}{need}", file=self.stream)
        else:
            print(f"  Dask dashboard: not served by this scheduler{need}", file=self.stream)

    def variant(self, row: dict, done: int, total: int) -> None:
        self.ran += 1
        self.failed += row.get("exit_status") != 0
        if self.quiet:
            return
        elapsed = time.perf_counter() - self.t0
        left = elapsed / self.ran * (total - done)
        eta = f"about {left:.0f} s left" if done < total else f"done in {elapsed:.0f} s"
        if self.tty:
            line = f"  {done}/{total} variants, {self.failed} without a design, {eta}"
            pad = " " * max(0, self.width - len(line))
            self.width = len(line)
            print(f"\r{line}{pad}", end="", file=self.stream, flush=True)
            return
        status = row.get("status") or "failed"
        mark = "pass" if row.get("passed") else "checks failed" if status == "ok" else status
        print(
            f"  [{done:>{len(str(total))}}/{total}] variant {row['variant']} {mark}"
            f"  ({elapsed:.0f} s, {eta})",
            file=self.stream,
        )

    def close(self) -> None:
        if self.tty and self.width and not self.quiet:
            print(file=self.stream)
            self.width = 0
