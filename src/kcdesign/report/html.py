"""The page frame of the report: sections, figures, tables, and the self-contained HTML.

Figures are drawn **in the page** by plotly.js from a small JSON description
(:attr:`Figure.plotly`, built as plain dicts: no plotly Python import, no image rendering), so
building the report costs milliseconds. plotly.js is inlined once in the head, so the page opens
offline and makes no request to any host. A PNG is rendered only where a static file is asked
for (``kcdesign design --figures png``): :func:`write_png_figures` calls each figure's
:attr:`Figure.static` (a matplotlib drawing). A section may still hand in a ready PNG
(:func:`figure_from_matplotlib`); it is embedded as an image and written to ``figures/``.
"""

from __future__ import annotations

import base64
import html
import io
import json
from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any


@dataclass(frozen=True)
class Figure:
    """A figure of the report.

    ``name`` is the file stem under ``figures/`` (``indenter-pressure``). Give ``plotly`` (a
    dict ``{"data": [...], "layout": {...}}`` that plotly.js draws in the page), or ``png``
    bytes (embedded as an image), or an older ``plotly_div``. ``static`` draws the same figure
    with matplotlib (it returns a matplotlib Figure) for ``--figures png``.
    """

    name: str
    caption: str
    png: bytes = b""
    plotly_div: str = ""
    plotly: dict[str, Any] | None = None
    static: Callable[[], Any] | None = field(default=None, compare=False, repr=False)


@dataclass(frozen=True)
class Section:
    """One section of the report: an id (anchor), a title, HTML body, figures."""

    id: str
    title: str
    body_html: str
    figures: tuple[Figure, ...] = field(default_factory=tuple)


def figure_from_matplotlib(fig: Any, name: str, caption: str, *, dpi: int = 110) -> Figure:
    """Render a matplotlib Figure to PNG, close it, and wrap it as a report Figure."""
    return Figure(name=name, caption=caption, png=png_bytes(fig, dpi=dpi))


def _plain(obj: Any) -> Any:
    """numpy arrays and scalars as plain lists and numbers (for the page's JSON)."""
    if hasattr(obj, "tolist"):
        return obj.tolist()
    raise TypeError(f"not JSON serialisable: {type(obj).__name__}")


def _js(obj: Any) -> str:
    """A JavaScript literal of ``obj`` (NaN and Infinity stay: valid JS, gaps in plotly)."""
    text = json.dumps(obj, default=_plain, separators=(",", ":"), allow_nan=True)
    return text.replace("</", "<\\/")


def png_bytes(fig: Any, *, dpi: int = 110) -> bytes:
    """A matplotlib Figure as PNG bytes (closed afterwards)."""
    import matplotlib.pyplot as plt

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi, bbox_inches="tight")
    plt.close(fig)
    return buf.getvalue()


def write_png_figures(figures: Sequence[Figure], folder: str | Path) -> list[Path]:
    """Write every figure as ``folder/<name>.png``: its PNG, or its matplotlib drawing.

    Figures with neither (a purely interactive view) are skipped. Returns the files written.
    """
    import matplotlib

    matplotlib.use("Agg")
    out = Path(folder)
    out.mkdir(parents=True, exist_ok=True)
    written = []
    for f in figures:
        data = f.png or (png_bytes(f.static()) if f.static is not None else b"")
        if data:
            path = out / f"{f.name}.png"
            path.write_bytes(data)
            written.append(path)
    return written


def plotly_div(fig: Any) -> str:
    """A plotly figure as a div that needs plotly.js already on the page (no CDN)."""
    return fig.to_html(
        full_html=False, include_plotlyjs=False, config={"displaylogo": False, "responsive": True}
    )


def table_html(
    header: Sequence[str], rows: Sequence[Sequence[Any]], *, classes: Sequence[str] = ()
) -> str:
    """An HTML table; cells are escaped; a row class per row may be given (``pass``/``fail``)."""
    head = "".join(f"<th>{html.escape(str(h))}</th>" for h in header)
    body = []
    for i, row in enumerate(rows):
        cls = f' class="{classes[i]}"' if i < len(classes) and classes[i] else ""
        cells = "".join(f"<td>{html.escape(str(c))}</td>" for c in row)
        body.append(f"<tr{cls}>{cells}</tr>")
    return f"<table><thead><tr>{head}</tr></thead><tbody>{''.join(body)}</tbody></table>"


_CSS = """
body{font-family:system-ui,-apple-system,Segoe UI,Roboto,sans-serif;max-width:1100px;
margin:2em auto;padding:0 1em;color:#1d2330;line-height:1.45}
h1{font-size:1.7em;margin-bottom:.2em} h2{border-bottom:2px solid #d0d6e2;padding-bottom:.2em;
margin-top:2em} table{border-collapse:collapse;margin:.8em 0;font-size:.92em}
th,td{border:1px solid #d0d6e2;padding:.3em .6em;text-align:left} th{background:#eef1f6}
tr.pass td:last-child{color:#11772e;font-weight:600} tr.fail td:last-child{color:#b3261e;
font-weight:700} figure{margin:1em 0} figure img{max-width:100%;border:1px solid #e3e7ef}
figcaption{font-size:.9em;color:#4a5368} .plot{width:100%}
.glance td:first-child{white-space:nowrap;font-weight:600} pre.terminal{background:#f7f8fa;
padding:.6em;overflow-x:auto;font-size:.85em} nav a{margin-right:1em} .warn{background:#fff5d6;
border-left:4px solid #e0a800;padding:.4em .8em} footer{margin-top:3em;font-size:.85em;
color:#4a5368;border-top:1px solid #d0d6e2;padding-top:.6em} code{background:#f2f4f8;
padding:0 .2em}
"""


#: Defaults of every in-page figure's layout: legends outside the data, margins fitted.
_BASE_LAYOUT: dict[str, Any] = {
    "margin": {"l": 10, "r": 10, "t": 40, "b": 10},
    "font": {"size": 12},
    "legend": {"x": 1.02, "xanchor": "left", "y": 1.0, "yanchor": "top"},
    "paper_bgcolor": "white",
    "plot_bgcolor": "white",
}
_AXIS = {"automargin": True, "showline": True, "linecolor": "#888", "gridcolor": "#e5e8ee"}
_CONFIG = {"displaylogo": False, "responsive": True, "displayModeBar": "hover"}


def _merged_layout(layout: dict[str, Any]) -> dict[str, Any]:
    out = {**_BASE_LAYOUT, **layout}
    for key in list(out):
        if key.startswith(("xaxis", "yaxis")) and isinstance(out[key], dict):
            out[key] = {**_AXIS, **out[key]}
    out.setdefault("xaxis", dict(_AXIS))
    out.setdefault("yaxis", dict(_AXIS))
    if "scene" in out:
        out["xaxis"] = {"visible": False}
        out["yaxis"] = {"visible": False}
    return out


def _figure_html(fig: Figure) -> str:
    cap = html.escape(fig.caption)
    parts = [f'<figure id="fig-{fig.name}" class="figure">']
    if fig.plotly is not None:
        layout = _merged_layout(fig.plotly.get("layout", {}))
        height = int(layout.get("height", 420))
        parts.append(
            f'<div class="plot" id="plot-{fig.name}" style="height:{height}px"></div>'
            f'<script type="text/javascript">Plotly.newPlot("plot-{fig.name}",'
            f"{_js(fig.plotly.get('data', []))},{_js(layout)},{_js(_CONFIG)});</script>"
        )
    elif fig.plotly_div:
        parts.append(f'<div class="interactive">{fig.plotly_div}</div>')
    elif fig.png:
        data = base64.b64encode(fig.png).decode("ascii")
        parts.append(f'<img alt="{cap}" src="data:image/png;base64,{data}">')
    parts.append(f"<figcaption>{cap}</figcaption></figure>")
    return "".join(parts)


def plotly_js_path() -> Path:
    """The plotly.js library file shipped with the plotly package, found without importing it."""
    import importlib.util

    spec = importlib.util.find_spec("plotly")
    if spec is None or not spec.submodule_search_locations:
        from kcdesign.errors import MissingDependency

        raise MissingDependency("the report needs plotly: pip install plotly")
    return Path(next(iter(spec.submodule_search_locations))) / "package_data" / "plotly.min.js"


def page_parts(
    title: str, sections: Sequence[Section], *, footer_html: str = ""
) -> Iterator[str | Path]:
    """The report page in order: its text, and plotly.js as the library file's path.

    ``"".join`` of the parts, the file read as text, is :func:`render_html`; :func:`write_page`
    writes them one by one, the figures' HTML made as it goes and the 4.6 MB library copied
    file to file, so the page is never held whole (issue 13: that was the report's 25 MB
    transient, the run's peak memory).
    """
    needs_plotly = any(f.plotly is not None or f.plotly_div for s in sections for f in s.figures)
    nav = "".join(f'<a href="#{s.id}">{html.escape(s.title)}</a>' for s in sections)
    yield (
        '<!DOCTYPE html><html lang="en"><head><meta charset="utf-8">'
        f'<meta name="viewport" content="width=device-width, initial-scale=1">'
        f"<title>{html.escape(title)}</title><style>{_CSS}</style>"
    )
    if needs_plotly:
        yield '<script type="text/javascript">'
        yield plotly_js_path()
        yield "</script>"
    yield f"</head><body><h1>{html.escape(title)}</h1><nav>{nav}</nav>"
    for s in sections:
        yield f'<section id="{s.id}"><h2>{html.escape(s.title)}</h2>{s.body_html}'
        for f in s.figures:
            yield _figure_html(f)
        yield "</section>"
    yield f"<footer>{footer_html}</footer></body></html>"


def render_html(title: str, sections: Sequence[Section], *, footer_html: str = "") -> str:
    """The whole report page as one self-contained HTML string (:func:`page_parts` joined)."""
    return "".join(
        p if isinstance(p, str) else p.read_text(encoding="utf-8")
        for p in page_parts(title, sections, footer_html=footer_html)
    )


def write_page(path: str | Path, parts: Iterable[str | Path]) -> None:
    """Write :func:`page_parts` to ``path`` as UTF-8, part by part (the same bytes as
    :func:`render_html` encoded; library files copied as they are)."""
    import shutil

    with open(path, "wb") as out:
        for part in parts:
            if isinstance(part, str):
                out.write(part.encode("utf-8"))
            else:
                with open(part, "rb") as src:
                    shutil.copyfileobj(src, out)
