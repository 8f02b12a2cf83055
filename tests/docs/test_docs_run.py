"""Docs that run: every ``kcdesign`` command of README.md and docs/guide/*.md, in reading order.

The commands run in one temporary folder holding the shipped sample files the guide names
(``l-bracket.step``, ``hex-holder.csv`` from ``src/kcdesign/examples/``) and every file block
the docs tell the reader to save (``<!-- file: die.toml -->``), so a command that relies on an
earlier one's output (``wafer-die-design/contacts.csv``) or clashes with it (an existing
``candidates.csv``) fails here as it would for a reader. Each must end with the status its
line states (0 unless a comment says ``exit N``).

They run in-process through :func:`kcdesign.cli.main` (the command's own argument parsing,
errors and exit statuses; only the interpreter start-up is shared, which saves ~2 s a
command). Every command runs, the three ``kcdesign study`` commands of the study guide too (34
complete design runs on a Dask LocalCluster, the largest share of this test's time). One
measure keeps the test fast, stated here rather than hidden: a ``design`` whose spec is the
same as one already run (compared as the spec with every default written out,
:func:`kcdesign.spec.dump_spec`) gets a copy of that output: the README's ``--example
wafer-die`` and spec.md's complete example are the same design, checked by
``tests/docs/test_spec_example.py``.
"""

from __future__ import annotations

import importlib.util
import shutil
import sys
from pathlib import Path

if "_docs_blocks" not in sys.modules:  # tests/docs/_blocks.py (pytest's importlib mode)
    _spec = importlib.util.spec_from_file_location(
        "_docs_blocks", Path(__file__).with_name("_blocks.py")
    )
    sys.modules["_docs_blocks"] = importlib.util.module_from_spec(_spec)
    _spec.loader.exec_module(sys.modules["_docs_blocks"])
_blocks = sys.modules["_docs_blocks"]

ROOT = _blocks.ROOT
SAMPLES = ("l-bracket.step", "hex-holder.csv")


#: the study guide's commands -> the number of variants each runs
STUDIES = {
    "study die.toml --vary part.mass_kg=log:0.01:0.4:6 -o mass-study": 6,
    "study die.toml --vary layout.margin=0.01,0.1,0.3 --vary environment.friction=0.5:3:6 "
    "-o grid": 18,
    "study --example mass-sweep -o mass-sweep": 10,
}


def _documented() -> list[tuple[object, list[object]]]:
    return [(b, _blocks.commands(b)) for b in _blocks.all_blocks()]


def test_the_docs_have_the_commands_a_reader_types():
    """The extraction finds the README's quick start and the guide's commands (not zero)."""
    cmds = [c for _, cs in _documented() for c in cs]
    texts = [" ".join(c.argv) for c in cmds]
    assert texts[0] == "design --example wafer-die -o wafer-die-design"
    assert cmds[0].where == "README.md:15"
    assert (
        "stability wafer-die-design/contacts.csv --friction 2.2 --mass-kg 0.00052 "
        "--indenter-radius-mm 5 --indenter aluminium --object silicon"
    ) in texts
    for sub in ("candidates", "layout", "indenter", "stability", "suspension", "wear",
                "accuracy", "seating", "study", "design"):  # fmt: skip
        assert any(c.argv[0] == sub for c in cmds), sub
    assert len(cmds) >= 25
    # the shipped samples the guide names are the ones this test copies
    index = (ROOT / "docs" / "guide" / "index.md").read_text(encoding="utf-8")
    for name in SAMPLES:
        assert f"`{name}`" in index
        assert (ROOT / "src" / "kcdesign" / "examples" / name).is_file()
    assert set(STUDIES) <= set(texts), set(STUDIES) - set(texts)


def _design_spec_text(argv: tuple[str, ...], cwd: Path) -> str | None:
    """The full spec a ``kcdesign design`` command would run (None when it is not one)."""
    from kcdesign.spec import dump_spec, load_example, load_spec

    if argv[0] != "design" or "--list-examples" in argv:
        return None
    if "--example" in argv:
        return dump_spec(load_example(argv[argv.index("--example") + 1]))
    return dump_spec(load_spec(cwd / argv[1]))


def _output(argv: tuple[str, ...]) -> str:
    return argv[argv.index("-o") + 1]


def test_every_documented_command_runs_in_order(tmp_path, monkeypatch, run_cli):
    for name in SAMPLES:
        shutil.copy(ROOT / "src" / "kcdesign" / "examples" / name, tmp_path / name)
    monkeypatch.chdir(tmp_path)
    designs: dict[str, Path] = {}
    ran = []
    for block, cmds in _documented():
        if block.file_name:
            (tmp_path / block.file_name).write_text(block.text, encoding="utf-8")
        for cmd in cmds:
            text = " ".join(cmd.argv)
            spec_text = _design_spec_text(cmd.argv, tmp_path)
            writes_folder = spec_text is not None or text in STUDIES
            out = tmp_path / _output(cmd.argv) if writes_folder else None
            if spec_text in designs and cmd.status == 0:
                # the same design again: its output, not a second run (module docstring)
                if out.exists():
                    assert "--force" in cmd.argv, f"{cmd.where}: {out} exists; the run would exit 2"
                    shutil.rmtree(out)
                shutil.copytree(designs[spec_text], out)
                ran.append(cmd.text)
                continue
            code, stdout, stderr = run_cli(*cmd.argv)
            assert code == cmd.status, f"{cmd.where}: `{cmd.text}` exited {code}:\n{stderr}"
            if cmd.status == 0:
                assert stdout.strip() or (out is not None), f"{cmd.where}: no output"
            if spec_text is not None and code == 0:
                designs[spec_text] = out
                assert (out / "report.html").is_file()
                assert (out / "contacts.csv").is_file()
            ran.append(cmd.text)
    assert len(ran) >= 25
    # what the later commands read is what the earlier ones wrote
    assert (tmp_path / "candidates.csv").is_file()
    assert (tmp_path / "hex-candidates.csv").is_file()
    assert (tmp_path / "die-design" / "result.json").is_file()
    _check_studies(tmp_path)


def _check_studies(folder: Path) -> None:
    """Each documented study wrote one row per variant, each a finished design, and its page."""
    import csv

    for text, variants in STUDIES.items():
        out = folder / _output(tuple(text.split()))
        with open(out / "study.csv", newline="", encoding="utf-8") as f:
            rows = list(csv.DictReader(f))
        assert len(rows) == variants, (text, len(rows))
        assert {r["status"] for r in rows} == {"ok"}, (text, [r["reason"] for r in rows])
        assert (out / "study.html").is_file()
        assert (out / "study.parquet").is_file()
