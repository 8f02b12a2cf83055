"""The whole design report: a one-screen summary, one section per guideline, assumptions, footer.

Only :class:`~kcdesign.design.DesignResult`'s public fields are read here; each stage's section
comes from its own module.
"""

from __future__ import annotations

import datetime as _dt
import html
import math
import platform

import numpy as np

from kcdesign import __version__
from kcdesign.report.accuracy import accuracy_section
from kcdesign.report.html import (
    Figure,
    Section,
    page_parts,
    render_html,
    table_html,
    write_page,
)
from kcdesign.report.indenter import indenter_section
from kcdesign.report.layout import layout_section
from kcdesign.report.part import part_section
from kcdesign.report.seating import seating_section
from kcdesign.report.stability import stability_section
from kcdesign.report.suspension import suspension_section
from kcdesign.report.wear import wear_section

#: An outline vertex whose direction turns by more than this is a corner of the section.
CORNER_TURN_DEG = 30.0


def _fmt(value: float, unit: str = "") -> str:
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "-"
    text = f"{value:.4g}"
    return f"{text} {unit}".strip()


def section_corners_m(outline_m) -> np.ndarray:
    """Corners of the section outline polylines (vertices turning by > CORNER_TURN_DEG), m."""
    corners = []
    for poly in outline_m or ():
        xy = np.asarray(poly, dtype=float)[:, :2]
        if len(xy) > 2 and np.allclose(xy[0], xy[-1]):
            xy = xy[:-1]
        n = len(xy)
        for i in range(n):
            a, b = xy[i] - xy[i - 1], xy[(i + 1) % n] - xy[i]
            na, nb = np.linalg.norm(a), np.linalg.norm(b)
            if na == 0 or nb == 0:
                continue
            turn = math.degrees(math.acos(np.clip(np.dot(a, b) / (na * nb), -1.0, 1.0)))
            if turn > CORNER_TURN_DEG:
                corners.append(xy[i])
    return np.array(corners).reshape(-1, 2)


def describe_contacts(result) -> str:
    """Where the side contacts sit, in words: distance to the nearest corner of the section."""
    corners = section_corners_m(result.candidates.outline_m)
    lay = result.layout
    if not len(corners):
        return "four side contacts on the section (no sharp corners)"
    parts = []
    near = []
    for p in lay.points_m[:, :2]:
        d = np.linalg.norm(corners - p, axis=1)
        j = int(np.argmin(d))
        near.append(j)
        parts.append(f"{d[j] * 1e3:.2f} mm")
    distinct = sorted(set(near))
    where = f"near {len(distinct)} corner{'s' if len(distinct) > 1 else ''}"
    if len(distinct) == 2:
        a, b = corners[distinct[0]], corners[distinct[1]]
        if np.linalg.norm(a + b) < 1e-3 * np.linalg.norm(a - b):
            where = "near two opposite corners"
    return f"{where} (distances to the nearest corner: {', '.join(parts)})"


def _checks_table(result) -> str:
    from kcdesign.report.glance import check_words

    rows, classes = [], []
    for c in result.checks:
        value, limit = check_words(c)
        rows.append((c.name, value, limit, c.comment, "pass" if c.passed else "FAIL"))
        classes.append("pass" if c.passed else "fail")
    return table_html(["check", "value", "limit", "basis", "verdict"], rows, classes=classes)


def _yes_no(flag) -> str:
    return "-" if flag is None else ("feasible" if flag else "infeasible")


def reference_rows(result) -> list[tuple[str, str, str, str]]:
    """Rows (quantity, reference, kcdesign, why they differ) for the ``[reference]`` table."""
    ref = result.spec.reference
    ind = result.indenter
    rows: list[tuple[str, str, str, str]] = []
    if ref.contacts:
        rows.append(
            (
                "side contacts",
                ref.contacts,
                describe_contacts(result),
                f"indenter room checked ({html.escape(str(result.contacts.body.model))}); "
                f"edge clearance {result.candidates.edge_clearance_m * 1e3:g} mm",
            )
        )
    if ref.indenter_radius_mm is not None:
        from kcdesign.contact import size_indenter

        theirs = size_indenter(
            ind.force_n,
            ind.indenter,
            ind.part,
            pressure_ratio=ind.pressure_ratio,
            radius_m=ref.indenter_radius_mm * 1e-3,
        )
        why = (
            f"at {ref.indenter_radius_mm:g} mm the peak pressure is "
            f"{theirs.peak_pressure_pa / 1e6:.1f} MPa "
            + ("&gt;" if not theirs.ok else "&le;")
            + f" {ind.allowable_pressure_pa / 1e6:.1f} MPa allowable; the minimum "
            f"{ind.radius_exact_m * 1e3:.3f} mm is rounded up, not to the nearest"
        )
        rows.append(
            ("indenter radius", f"{ref.indenter_radius_mm:g} mm", f"{ind.radius_m * 1e3:g} mm", why)
        )
    bare = next((c for c in result.carrier_studies if c.added_mass_kg == 0), None)
    if bare is not None and (
        ref.tangential_force_limit_n is not None or ref.suspension_feasible is not None
    ):
        rows.append(
            (
                "slip limit, part alone",
                _fmt(ref.tangential_force_limit_n, "N"),
                _fmt(bare.suspension.tangential_force_limit_n, "N"),
                _slip_note(bare.suspension),
            )
        )
        rows.append(
            (
                "suspension, part alone",
                _yes_no(ref.suspension_feasible),
                _yes_no(bare.suspension.feasible),
                _bounds_note(bare.suspension),
            )
        )
    if ref.carrier_kg is not None:
        withc = next(
            (c for c in result.carrier_studies if math.isclose(c.added_mass_kg, ref.carrier_kg)),
            None,
        )
        if withc is not None:
            rows.append(
                (
                    f"slip limit, with {ref.carrier_kg * 1e3:g} g carrier",
                    _fmt(ref.carrier_tangential_force_limit_n, "N"),
                    _fmt(withc.suspension.tangential_force_limit_n, "N"),
                    _slip_note(withc.suspension),
                )
            )
            rows.append(
                (
                    f"suspension, with {ref.carrier_kg * 1e3:g} g carrier",
                    _yes_no(ref.carrier_suspension_feasible),
                    _yes_no(withc.suspension.feasible),
                    _bounds_note(withc.suspension),
                )
            )
    return rows


def _slip_note(susp) -> str:
    equal = susp.friction * susp.total_mass_kg * susp.gravity_m_s2 / 3
    return (
        f"mu x the least-loaded support's normal load, from the statics of the chosen star; "
        f"with three equal loads (mu m g / 3, g = {susp.gravity_m_s2:g} m/s2) it would be "
        f"{equal:.4g} N"
    )


def _bounds_note(susp) -> str:
    b = susp.bounds
    return (
        f"within t &ge; {b.min_thickness_m * 1e3:g} mm, {b.min_width_m * 1e3:g} &le; b &le; "
        f"{b.max_width_m * 1e3:g} mm, L &le; {b.max_length_m * 1e3:g} mm, slip and fatigue "
        f"safety factors {susp.slip_safety_factor:g} and {susp.fatigue_safety_factor:g}"
    )


def summary_section(result) -> Section:
    """The one-screen summary: the design at a glance, the checks, the reference comparison."""
    verdict = (
        "All checks pass."
        if result.passed
        else "Some checks FAIL: see the table and the sections below."
    )
    from kcdesign.report.glance import glance_html

    body = f"<h3>The design at a glance</h3>{glance_html(result)}<h3>Checks</h3><p>{verdict}</p>"
    body += _checks_table(result)
    ref = result.spec.reference
    rows = reference_rows(result)
    if rows:
        head = ["quantity", f"reference ({ref.source or 'given'})", "kcdesign", "note"]
        # the note column holds pre-escaped HTML entities: build the table by hand
        cells = "".join(
            "<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in r[:3]) + f"<td>{r[3]}</td></tr>"
            for r in rows
        )
        body += (
            "<h3>Against the reference design</h3><table><thead><tr>"
            + "".join(f"<th>{html.escape(h)}</th>" for h in head)
            + f"</tr></thead><tbody>{cells}</tbody></table>"
        )
    return Section(id="summary", title="Summary", body_html=body)


def assumptions_section(result) -> Section:
    """Assumptions of the models, the warnings of the run, and what was computed how."""
    spec = result.spec
    items = [
        "The part is rigid; contacts are points on its surface; all side contacts act in the "
        f"plane z = {result.candidates.contact_height_m * 1e3:.3g} mm of the part frame "
        "(origin at the centre of mass).",
        f"Friction mu = {result.stability.friction:g} ({spec.environment.name}); the layout "
        "metric (S11-S13) is frictionless, the stability check uses linearised cones inside "
        "the true cone.",
        "Hertz contact is elastic and frictionless; the 0.8 rule is a particle rule, the first "
        "subsurface yield is reported beside it.",
        f"Indenter bodies: {html.escape(str(result.contacts.body.model))}; the layout rejects "
        "sets whose bodies intersect each other or the part.",
        "Leaf springs: Euler-Bernoulli beams, small deflections; folded units as clamped-guided "
        "leaves in series (see the suspension section).",
        f"Wear: the thesis's kinematic Monte-Carlo, variant '{spec.wear.variant}', "
        f"{spec.wear.iterations} placements; outgassing areas are upper bounds (whole part "
        "surface, full indenter spheres, both faces of every leaf).",
    ]
    body = "<ul>" + "".join(f"<li>{i}</li>" for i in items) + "</ul>"
    if result.warnings:
        body += "<h3>Warnings</h3>" + "".join(
            f'<p class="warn">{html.escape(w)}</p>' for w in result.warnings
        )
    else:
        body += "<p>No warnings.</p>"
    times = table_html(
        ["stage", "seconds"], [(k, f"{v:.2f}") for k, v in result.stage_seconds.items()]
    )
    body += f"<h3>Run time per stage</h3>{times}"
    total = sum(result.stage_seconds.values())
    if 0 < result.run_seconds < total:
        body += (
            "<p>Stability and the accuracy stage's search for the least sensitive layout ran in "
            "a second process beside guideline one, wear and seating: the run took "
            f"{result.run_seconds:.2f} s, the stages {total:.2f} s together.</p>"
        )
    return Section(id="assumptions", title="Assumptions and warnings", body_html=body)


def _part(result) -> Section:
    return part_section(result.part, result.candidates)


def _layout(result) -> Section:
    return layout_section(
        result.contacts.side,
        outline=result.candidates.outline_m,
        bottom=result.contacts.supports,
        room=result.contacts.layout,
    )


def _indenter(result) -> Section:
    sizes = [x * 1e-3 for x in result.spec.indenter.sizes_mm] or None
    return indenter_section(result.indenter, sizes_m=sizes, body=result.contacts.body)


def _suspension(result) -> Section:
    g1 = result.guideline_one
    return suspension_section(g1.placement, g1.suspension, objective=spring_objective(result))


def _stability(result) -> Section:
    return stability_section(result.stability, [r["name"] for r in result.contact_rows()])


def _wear(result) -> Section:
    return wear_section(
        result.wear.comparison,
        result.wear.sweep,
        design_mass_kg=result.wear.design_mass_kg,
        outgassing=result.wear.outgassing,
    )


def _seating(result) -> Section | None:
    return seating_section(result.seating, result.indenter) if result.seating else None


def _accuracy(result) -> Section | None:
    if getattr(result, "accuracy", None) is None:
        return None
    return accuracy_section(
        result.accuracy.analysis,
        outline_m=result.candidates.outline_m,
        layouts=result.accuracy.layouts,
    )


def spring_objective(result) -> str:
    """Which rule chose the springs' dimensions, in words (from the sizing itself)."""
    s = result.guideline_one.suspension
    parts = [
        f"{label}: {sizing.objective}."
        for label, sizing in (("Side leaves", s.side), ("Bottom units", s.bottom))
        if getattr(sizing, "objective", "")
    ]
    return " ".join(parts)


#: The report's sections after the summary, in the order of the method: one line per stage.
#: Each is ``section(result) -> Section | None`` (None: the stage did not run). A stage that
#: brings its own section (accuracy, seating) adds its line here.
SECTIONS = (
    _part,
    _layout,
    _indenter,
    _suspension,
    _stability,
    _wear,
    _seating,
    _accuracy,
)


def design_report(result) -> tuple[str, list[Figure]]:
    """Report HTML and its figures that carry PNG bytes, for a DesignResult.

    Figures drawn in the page (``Figure.plotly``) are not rendered here: :func:`report_figures`
    gives all of them for ``write_png_figures`` (``kcdesign design --figures png``).
    """
    html_text, figures = build_design_report(result)
    return html_text, [f for f in figures if f.png]


def build_design_report(result) -> tuple[str, list[Figure]]:
    """Report HTML and every figure of the report (drawn in the page or as PNG)."""
    title, sections, footer = _report_pieces(result)
    figures = [f for s in sections for f in s.figures]
    return render_html(title, sections, footer_html=footer), figures


def write_design_report(result, path) -> None:
    """Write the report page to ``path`` part by part (the bytes of :func:`design_report`'s
    HTML, never held whole in memory: :func:`kcdesign.report.html.page_parts`)."""
    title, sections, footer = _report_pieces(result)
    write_page(path, page_parts(title, sections, footer_html=footer))


def _report_pieces(result) -> tuple[str, list[Section], str]:
    """The report's title, its sections and its footer (stamped with the run time and now)."""
    sections = [summary_section(result)]
    for make in SECTIONS:
        section = make(result)
        if section is not None:
            sections.append(section)
    sections.append(assumptions_section(result))
    seconds = result.run_seconds or sum(result.stage_seconds.values())
    spec = result.spec
    footer = (
        f"kcdesign {__version__} · Python {platform.python_version()} · "
        f"spec: {html.escape(spec.source or 'built-in')} (as used: spec.toml) · "
        f"seeds: placement {spec.placement.seed}, wear {spec.wear.seed} · "
        f"run time {seconds:.2f} s · {_dt.datetime.now(_dt.UTC):%Y-%m-%d %H:%M} UTC"
    )
    title = spec.title or f"Kinematic coupling design: {spec.part.name}"
    return title, sections, footer


def report_figures(result) -> list[Figure]:
    """Every figure of the report (for ``--figures png``)."""
    _, sections, _ = _report_pieces(result)  # the sections alone: no page to render
    return [f for s in sections for f in s.figures]
