"""The report page written part by part (issue 13: never held whole, the run's peak memory)."""

from __future__ import annotations

import re

from kcdesign.report.design import build_design_report, write_design_report
from kcdesign.report.html import (
    Figure,
    Section,
    page_parts,
    plotly_js_path,
    render_html,
    write_page,
)

_NOW = re.compile(rb"\d{4}-\d\d-\d\d \d\d:\d\d UTC")  # the footer's stamp, to the minute


def test_the_streamed_report_has_the_bytes_of_the_joined_one(wafer_die_result, tmp_path):
    path = tmp_path / "report.html"
    write_design_report(wafer_die_result, path)
    joined = build_design_report(wafer_die_result)[0].encode("utf-8")
    written = path.read_bytes()
    assert _NOW.sub(b"", written) == _NOW.sub(b"", joined)
    assert plotly_js_path().read_bytes() in written  # the library, copied as it is
    assert len(written) > 4_000_000


def test_a_page_without_plotly_names_no_library_and_round_trips(tmp_path):
    sections = [
        Section(id="a", title="A <b>", body_html="<p>µ ≤ 2.2</p>"),
        Section(id="b", title="B", body_html="", figures=[Figure(name="f", caption="c", png=b"x")]),
    ]
    parts = list(page_parts("T", sections, footer_html="end"))
    assert all(isinstance(p, str) for p in parts)  # no plotly figure: no library file
    write_page(tmp_path / "p.html", parts)
    text = render_html("T", sections, footer_html="end")
    assert (tmp_path / "p.html").read_bytes() == text.encode("utf-8")
    assert text.startswith("<!DOCTYPE html>")
    assert text.endswith("<footer>end</footer></body></html>")
    assert "<h2>A &lt;b&gt;</h2><p>µ ≤ 2.2</p>" in text
