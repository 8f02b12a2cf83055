"""Writing a design's outputs: result.json, report, figures, contacts.csv, fixture.glb, spec.toml.

:func:`write_design` follows the one output protocol (:mod:`kcdesign.outdir`): checked before
the run, locked, staged beside OUTDIR and renamed into place once. The JSON encoder is
:func:`kcdesign.output.to_json`, the one the CLI prints with.
"""

from __future__ import annotations

import json
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from kcdesign.output import to_json
from kcdesign.pipeline.result import DesignResult
from kcdesign.spec import dump_spec


def build_report(result: DesignResult) -> tuple[str, list[Any]]:
    """The report HTML and its figures."""
    from kcdesign.report.design import design_report

    return design_report(result)


def result_schema() -> dict[str, Any]:
    """The JSON Schema of result.json shipped in the package."""
    text = resources.files("kcdesign").joinpath("data/result.schema.json").read_text("utf-8")
    return json.loads(text)


def check_outdir(outdir: str | Path, *, force: bool = False) -> Path:
    """Refuse an output folder that cannot be written, before the run (fail fast).

    See :func:`kcdesign.outdir.check_target`.

    Raises
    ------
    InputError
        ``outdir`` is a file, has a file as a parent, cannot be written, has an empty or too long
        name, or is a non-empty folder and ``force`` is False.
    """
    from kcdesign.outdir import check_target

    return check_target(outdir, folder=True, force=force)


def write_design(result: DesignResult, outdir: str | Path, *, force: bool = False) -> Path:
    """Write the design's outputs into ``outdir`` (checked, locked, staged, renamed once).

    ``result.json``, ``report.html``, ``figures/*.png``, ``contacts.csv`` (CAD frame, mm),
    ``fixture.glb`` (the part with an indenter sphere at every contact) and ``spec.toml`` (the
    spec as used), by :func:`write_design_files` through :func:`kcdesign.outdir.output_folder`,
    so an interrupted run leaves no partial folder.

    Raises
    ------
    InputError
        As :func:`check_outdir`, or another process is writing ``outdir``.
    """
    from kcdesign.outdir import output_folder

    with output_folder(outdir, force=force) as staging:
        write_design_files(result, staging.path)
        return staging.commit()


def write_design_files(result: DesignResult, folder: str | Path) -> None:
    """Write the design's output files into the (staging) ``folder``."""
    from kcdesign.report.design import write_design_report
    from kcdesign.report.fixture import contacts_csv_text, fixture_scene, write_fixture_glb

    tmp = Path(folder)
    (tmp / "figures").mkdir()
    (tmp / "result.json").write_text(to_json(result.to_dict()) + "\n", encoding="utf-8")
    # figures live in the page (PNGs only with --figures png); written part by part
    write_design_report(result, tmp / "report.html")
    (tmp / "spec.toml").write_text(dump_spec(result.spec), encoding="utf-8")
    rows = result.contact_rows()
    radius = result.indenter.radius_m
    (tmp / "contacts.csv").write_text(
        contacts_csv_text(
            result.part,
            rows,
            radius,
            torque_length_m=result.spec.layout.torque_length_mm * 1e-3,
            friction=result.stability.friction,
        ),
        encoding="utf-8",
    )
    scene = fixture_scene(
        result.part.mesh,
        np.array([r["position_m"] for r in rows]),
        np.array([r["normal"] for r in rows]),
        [radius] * len(rows),
        to_cad=np.linalg.inv(result.part.transform),
    )
    write_fixture_glb(tmp / "fixture.glb", scene)
