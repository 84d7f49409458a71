"""``report.html``: one self-contained page (figures embedded as base64 PNG, no external files).

Also renders the summary table of ``docs/errata.md`` (Markdown with ``$…$`` TeX): the math is
typeset by KaTeX, embedded in the page (``report/vendor/``: its script and its style sheet with the
fonts inlined — the page needs no network and no other file); :func:`tex_to_html` gives the
Unicode/HTML text shown until (or if) the script runs.  The page names no absolute local path
(:func:`relative_paths`), its tables carry units and 4 significant digits, and it fits a 1280 px
window (tested in headless chromium: ``tests/report/test_browser.py``).
"""
from __future__ import annotations

import base64
import html
import re
import unicodedata
from pathlib import Path

from ..sim.verdict import STATUSES

# ------------------------------------------------------------------------------ TeX → HTML
_SYMBOLS = {
    "alpha": "α", "beta": "β", "gamma": "γ", "delta": "δ", "epsilon": "ε", "varepsilon": "ε", "eta": "η",
    "theta": "θ", "lambda": "λ", "mu": "μ", "rho": "ρ", "sigma": "σ", "phi": "φ", "psi": "ψ", "omega": "ω",
    "Gamma": "Γ", "Delta": "Δ", "Omega": "Ω", "Phi": "Φ", "Psi": "Ψ", "Theta": "Θ", "Lambda": "Λ",
    "le": "≤", "leq": "≤", "ge": "≥", "geq": "≥", "cdot": "·", "times": "×", "int": "∫", "approx": "≈",
    "to": "→", "infty": "∞", "pm": "±", "partial": "∂", "dots": "…", "ldots": "…", "cdots": "⋯",
    "lvert": "|", "rvert": "|", "vert": "|", "lVert": "‖", "rVert": "‖", "in": "∈", "neq": "≠", "ne": "≠",
    "sup": "sup", "min": "min", "max": "max", "exp": "exp", "sgn": "sgn", ",": " ", ";": " ", "quad": " ",
    "qquad": "  ", "left": "", "right": "", "{": "{", "}": "}", "|": "‖", "!": "", " ": " ",
}
_ACCENTS = {"dot": "\u0307", "ddot": "\u0308", "hat": "\u0302", "tilde": "\u0303", "bar": "\u0304",
            "widehat": "\u0302", "widetilde": "\u0303"}
_FONTS = {"mathrm", "text", "mathbf", "mathit", "operatorname", "boldsymbol", "mathcal"}


def _read_arg(s: str, i: int):
    """One TeX argument at ``s[i:]`` — a {group}, a \\command or one character. Returns (text, next)."""
    while i < len(s) and s[i] == " ":
        i += 1
    if i >= len(s):
        return "", i
    if s[i] == "{":
        depth, j = 0, i
        while j < len(s):
            if s[j] == "{" and (j == 0 or s[j - 1] != "\\"):
                depth += 1
            elif s[j] == "}" and s[j - 1] != "\\":
                depth -= 1
                if depth == 0:
                    return s[i + 1:j], j + 1
            j += 1
        return s[i + 1:], len(s)
    if s[i] == "\\":
        m = re.match(r"\\([A-Za-z]+|.)", s[i:])
        return m.group(0), i + len(m.group(0))
    return s[i], i + 1


def tex_to_html(s: str) -> str:
    """Convert a small TeX math fragment to HTML text (Greek, accents, sub/superscripts, \\frac)."""
    out, i = [], 0
    while i < len(s):
        c = s[i]
        if c == "\\":
            m = re.match(r"\\([A-Za-z]+|.)", s[i:])
            name = m.group(1)
            i += len(m.group(0))
            if name in _ACCENTS:
                arg, i = _read_arg(s, i)
                inner = tex_to_html(arg)
                simple = len(arg) == 1 or arg.startswith(("\\", "("))
                out.append(inner + _ACCENTS[name] if simple else f"({inner}){_ACCENTS[name]}")
            elif name == "frac":
                a, i = _read_arg(s, i)
                b, i = _read_arg(s, i)
                fa, fb = tex_to_html(a), tex_to_html(b)
                wrap = lambda t, raw: t if len(raw) <= 1 or raw.startswith("\\") and len(raw) < 8 else f"({t})"  # noqa: E731
                out.append(f"{wrap(fa, a)}/{wrap(fb, b)}")
            elif name == "sqrt":
                a, i = _read_arg(s, i)
                out.append(f"√({tex_to_html(a)})")
            elif name in _FONTS:
                a, i = _read_arg(s, i)
                out.append(tex_to_html(a))
            else:
                out.append(html.escape(_SYMBOLS.get(name, name)))
        elif c in "_^":
            a, i = _read_arg(s, i + 1)
            tag = "sub" if c == "_" else "sup"
            out.append(f"<{tag}>{tex_to_html(a)}</{tag}>")
        elif c in "{}":
            i += 1
        else:
            out.append(html.escape(c))
            i += 1
    return unicodedata.normalize("NFC", "".join(out))


def md_inline(text: str) -> str:
    """Markdown inline → HTML: ``$math$``, ``**bold**``, ``*em*``, ```code```, [links](…)."""
    parts = re.split(r"(\$[^$]+\$|`[^`]+`)", text)
    out = []
    for p in parts:
        if p.startswith("$") and p.endswith("$") and len(p) > 1:
            out.append(f'<span class="m" data-tex="{html.escape(p[1:-1], quote=True)}">{tex_to_html(p[1:-1])}</span>')
        elif p.startswith("`") and p.endswith("`") and len(p) > 1:
            out.append(f"<code>{html.escape(p[1:-1])}</code>")
        else:
            t = html.escape(p)
            t = re.sub(r"\*\*(.+?)\*\*", r"<b>\1</b>", t)
            t = re.sub(r"(?<![*\w])\*(?!\s)(.+?)(?<!\s)\*(?![*\w])", r"<i>\1</i>", t)
            t = re.sub(r"\[([^\]]+)\]\(([^)]+)\)", r"\1", t)
            out.append(t)
    return "".join(out)


def _split_row(line: str) -> list[str]:
    """Cells of a Markdown table row; pipes inside ``$…$`` or escaped (``\\|``) are kept."""
    line = line.strip()
    if line.startswith("|"):
        line = line[1:]
    if line.endswith("|") and not line.endswith("\\|"):
        line = line[:-1]
    cells, cur, in_math, i = [], [], False, 0
    while i < len(line):
        ch = line[i]
        if ch == "\\" and i + 1 < len(line) and line[i + 1] == "|":
            cur.append("|")
            i += 2
            continue
        if ch == "$":
            in_math = not in_math
        if ch == "|" and not in_math:
            cells.append("".join(cur).strip())
            cur = []
        else:
            cur.append(ch)
        i += 1
    cells.append("".join(cur).strip())
    return cells


def errata_summary_html(path: Path | None) -> str:
    """The ``## Summary`` table of ``docs/errata.md`` as an HTML table (or a note if absent)."""
    if path is None or not Path(path).is_file():
        return (f'<p class="warn">docs/errata.md was not found next to the installed package '
                f'(looked at <code>{html.escape(str(path))}</code>); the errata summary is not shown.</p>')
    lines = Path(path).read_text(encoding="utf-8").splitlines()
    start = next((i for i, ln in enumerate(lines) if ln.strip().lower().startswith("## summary")), None)
    if start is None:
        return '<p class="warn">docs/errata.md has no "## Summary" section.</p>'
    rows = []
    for ln in lines[start + 1:]:
        if ln.startswith("#") or ln.strip() == "---":
            break
        if ln.strip().startswith("|"):
            rows.append(_split_row(ln))
    if len(rows) < 2:
        return '<p class="warn">docs/errata.md: the summary table could not be read.</p>'
    head, body = rows[0], [r for r in rows[1:] if not all(set(c) <= set("-: ") for c in r)]
    h = "".join(f"<th>{md_inline(c)}</th>" for c in head)
    b = "".join("<tr>" + "".join(f"<td>{md_inline(c)}</td>" for c in r) + "</tr>" for r in body)
    return f'<p>From <code>docs/{html.escape(Path(path).name)}</code>.</p><div class="scroll"><table class="errata"><tr>{h}</tr>{b}</table></div>'


# ----------------------------------------------------------------------------------- page
_CSS = """
body{font-family:system-ui,-apple-system,'Segoe UI',sans-serif;max-width:1180px;margin:2em auto;padding:0 1em;
color:#222;line-height:1.4;overflow-wrap:anywhere}
.scroll{max-width:100%;overflow-x:auto}td,th{overflow-wrap:normal;word-break:normal}td code{white-space:nowrap;word-break:normal}
table.metrics td{white-space:nowrap;text-align:right}table.metrics td:first-child{text-align:left}
code{white-space:pre-wrap;word-break:break-all}
h1{font-size:1.6em}h2{border-bottom:1px solid #ccc;padding-bottom:.2em;margin-top:2em}
table{border-collapse:collapse;font-size:.85em;margin:.6em 0}td,th{border:1px solid #ccc;padding:.25em .5em;
vertical-align:top}th{background:#f3f3f3}tr:nth-child(even) td{background:#fafafa}
.PASS{background:#d9f2d9!important;font-weight:bold}.FAIL{background:#f8d0d0!important;font-weight:bold}
.NA{background:#eee!important}.ok{color:#176317}.diverged,.error,.unbounded,.solver_failed{color:#b00000;font-weight:bold}.saturated{color:#a05a00;font-weight:bold}
figure{margin:1em 0;border:1px solid #e3e3e3;padding:.5em;background:#fff}figure img{max-width:100%}
figcaption{font-size:.9em;color:#444}.warn{color:#b00000}code{background:#f4f4f4;padding:0 .2em}
.m{font-family:'Cambria Math','STIX Two Math',serif}.grid{display:grid;grid-template-columns:1fr 1fr;gap:.6em}
.small{font-size:.85em;color:#555}
"""


def img_tag(path: Path, alt: str = "") -> str:
    """The figure at ``path`` as an embedded PNG (an .svg or .pdf figure: the PNG written beside it)."""
    path = Path(path)
    if path.suffix.lower() != ".png" and path.with_suffix(".png").is_file():
        path = path.with_suffix(".png")
    data = base64.b64encode(path.read_bytes()).decode("ascii")
    return f'<img alt="{html.escape(alt)}" src="data:image/png;base64,{data}">'


def _figure(path, caption) -> str:
    if path is None or not Path(path).is_file():
        return f'<figure><figcaption class="warn">{html.escape(caption)} — figure missing</figcaption></figure>'
    return f"<figure>{img_tag(path, caption)}<figcaption>{html.escape(caption)}</figcaption></figure>"


def _table(header, rows, classes=None, table_class: str = "") -> str:
    """An HTML table (inside a horizontally scrolling box); ``classes[i][j]``: CSS class of a cell."""
    h = "".join(f"<th>{c if isinstance(c, _Raw) else html.escape(str(c))}</th>" for c in header)
    body = []
    for i, r in enumerate(rows):
        row_cls = (classes or {}).get(i, {})
        body.append("<tr>" + "".join(
            f'<td class="{row_cls.get(j, "")}">{c if isinstance(c, _Raw) else html.escape(str(c))}</td>'
            for j, c in enumerate(r)) + "</tr>")
    attr = f" class='{table_class}'" if table_class else ""
    return f"<div class='scroll'><table{attr}><tr>{h}</tr>{''.join(body)}</table></div>"


class _Raw(str):
    """A table cell that is already HTML."""


#: units of the metric columns (shown in the headers)
UNITS = {"t_end": "s", "rms_e": "m", "max_abs_e": "m", "rms_e_final": "m", "max_abs_e_final": "m", "e_ss": "m",
         "settling_time_s": "s", "rms_u": "N", "max_abs_u": "N", "tv_u": "N", "wall_time_s": "s",
         "compile_time_s": "s", "div_t": "s"}
#: units of experiment results by the suffix of their name
_SUFFIX_UNITS = (("_rad_per_s", "rad/s"), ("_N_per_s", "N/s"), ("_m_per_s", "m/s"), ("_N", "N"), ("_m", "m"),
                 ("_s", "s"))


def _vendor(name: str) -> str:
    from importlib import resources

    try:
        return resources.files("frictionlab.report").joinpath("vendor", name).read_text(encoding="utf-8")
    except (FileNotFoundError, OSError):  # pragma: no cover - a broken install: the text fallback stays
        return ""


#: typesets every <span class="m" data-tex="…"> with the embedded KaTeX (errors render in place)
_KATEX_INIT = ("document.querySelectorAll('span.m[data-tex]').forEach(function(e){try{katex.render("
               "e.getAttribute('data-tex'),e,{throwOnError:false,strict:'ignore'});}catch(x){}});")


def _head(name: str) -> _Raw:
    """A column header with its unit and break opportunities after the underscores."""
    text = html.escape(name).replace("_", "_<wbr>")
    unit = UNITS.get(name)
    return _Raw(f"{text}" + (f" ({html.escape(unit)})" if unit else ""))


def _experiment_table(result: dict) -> str:
    """One experiment's numbers: quantity, value (4 significant digits), unit."""
    rows = []
    for k, v in result.items():
        if k in ("files", "wall_time_s") or isinstance(v, (dict, str)) or v is None:
            continue
        suffix = next((suf for suf, _ in _SUFFIX_UNITS if k.endswith(suf)), None)
        unit = dict(_SUFFIX_UNITS).get(suffix, "")
        name = k[: -len(suffix)] if suffix else k
        if isinstance(v, (list, tuple)):
            if len(v) > 8 or not all(isinstance(x, (int, float)) for x in v):
                continue  # signals (t_s, x_m …) belong to the CSV, not to the table
            value = ", ".join(_fmt_cell(float(x)) for x in v)
        elif isinstance(v, (int, float)) and not isinstance(v, bool):
            value = _fmt_cell(float(v))
        else:
            continue
        rows.append([name.replace("_", " "), value, unit or "–"])
    return _table(["quantity", "value", "unit"], rows) if rows else ""


def relative_paths(text: str, ctx: dict) -> str:
    """``text`` without absolute local paths: the output folder becomes ``…/NAME``, the source tree
    ``.``, the home folder ``~`` (embedded ``data:`` URIs are left as they are)."""
    import re

    import frictionlab

    out = Path(ctx["out_dir"]).resolve()
    repo = Path(frictionlab.__file__).resolve().parents[2]
    subs = [(str(out), f"…/{out.name}"), (str(repo), "."), (str(Path.home()), "~")]
    parts = re.split(r'(data:[^"\')\s]+)', text)
    for i, part in enumerate(parts):
        if not part.startswith("data:"):
            for a, b in subs:
                if a and a != "/":
                    part = part.replace(a, b)
            parts[i] = part
    return "".join(parts)


def render(ctx: dict) -> str:
    """The page from the ``reproduce`` context (see :func:`frictionlab.report.pipeline.reproduce`)."""
    parts = _page_head(ctx) + _claims_section(ctx) + _metrics_section(ctx) + _figure_sections(ctx) + _extras_sections(ctx)
    if ctx.get("investigations_html"):
        parts.append("<h2 id='investigations'>Investigations of the claims that fail</h2>")
        parts.append("<p>Variant runs (sampled loop, step, smoothing, printed law, a longer horizon); the verdicts "
                     "are unchanged.</p>")
        parts.append(ctx["investigations_html"])
    if ctx.get("servo_html"):
        parts.append(ctx["servo_html"])
    if ctx.get("emps_html"):
        parts.append(ctx["emps_html"])
    parts.append("<h2 id='errata'>Errata summary (docs/errata.md)</h2>")
    parts.append(ctx["errata_html"])
    parts += _how_section(ctx)
    parts.append(f"<script>{_vendor('katex.min.js')}</script><script>{_KATEX_INIT}</script></body></html>")
    return relative_paths("\n".join(parts), ctx)


def _page_head(ctx: dict) -> list:
    """The page's head, title, the counts of runs and verdicts, and the contents line."""
    claims, runs = ctx["claims"], ctx["runs"]
    n = {v: sum(c.verdict == v for c in claims) for v in ("PASS", "FAIL", "N/A")}
    counts = {s: sum(r.status == s for r in runs.values()) for s in STATUSES}
    tally = ", ".join(f"{c} {s.replace('_', ' ')}" for s, c in counts.items() if c or s in ("ok", "diverged"))
    return [f"<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'>"
            f"<meta name='viewport' content='width=device-width, initial-scale=1'><title>frictionlab reproduce</title>"
            f"<style>{_CSS}</style><style>{_vendor('katex.min.css')}</style></head><body>",
            "<h1>Reproduction of Wang, Ge &amp; Lee, “Adaptive Friction Compensation for Servo Mechanisms”, "
            "Section 4</h1>",
            f"<p>{len(runs)} scenarios run ({tally}); claims: "
            f"<b>{n['PASS']} PASS</b>, <b>{n['FAIL']} FAIL</b>, {n['N/A']} N/A. Produced {html.escape(ctx['date'])} "
            f"by <code>{html.escape(ctx['command'])}</code>.</p>",
            "<p class='small'>Contents: <a href='#claims'>claims</a> · <a href='#metrics'>metrics</a> · "
            "<a href='#figures'>Figs. 4.1–4.21</a> · <a href='#comparisons'>comparisons</a> · "
            "<a href='#experiments'>LuGre experiments</a> · <a href='#models'>friction models</a> · "
            + ("<a href='#servo'>digital servo</a> · " if ctx.get("servo_html") else "")
            + ("<a href='#emps'>EMPS twin</a> · " if ctx.get("emps_html") else "")
            + "<a href='#errata'>errata</a> · <a href='#how'>how this was produced</a></p>"]


def _claims_section(ctx: dict) -> list:
    """The claims of Section 4 with their verdicts, and the measured consequences of the errata."""
    parts = ["<h2 id='claims'>Claims of Section 4</h2>"]
    rows, cls = [], {}
    for i, c in enumerate(ctx["claims"]):
        rows.append([c.id, c.verdict, c.source, _Raw(f"<i>“{html.escape(c.statement)}”</i>"), c.check, c.numbers])
        cls[i] = {1: c.verdict.replace("/", "")}
    parts.append(_table(["id", "verdict", "source", "statement (quoted)", "check", "numbers"], rows, cls))
    if ctx.get("errata_lines"):
        parts.append("<p><b>Measured consequences of errata (derived vs printed):</b></p><ul>"
                     + "".join(f"<li>{html.escape(x)}</li>" for x in ctx["errata_lines"]) + "</ul>")
    return parts


#: the metrics tables of the page: title and columns (the rest go to a table "other")
_METRIC_GROUPS = (("tracking", ("t_end", "rms_e", "max_abs_e", "rms_e_final", "max_abs_e_final", "e_ss",
                                "settling_time_s")),
                  ("control effort and solver", ("rms_u", "max_abs_u", "tv_u", "steps", "rejected_steps",
                                                 "wall_time_s", "compile_time_s")))


def _metrics_section(ctx: dict) -> list:
    """The metrics per scenario: units in the headers, 4 significant digits, no column that is empty
    in every row; tracking and effort/solver numbers in two tables that fit the page, failures
    listed below."""
    parts = ["<h2 id='metrics'>Metrics per scenario</h2>"]
    mrows = ctx["metric_rows"]
    shown = {c for _, g in _METRIC_GROUPS for c in g} | {"scenario", "status", "message", "div_t", "div_channel",
                                                          "div_value"}
    rest = tuple(c for c in ctx["metric_columns"] if c not in shown)
    for title, group in _METRIC_GROUPS + ((("other", rest),) if rest else ()):
        cols = ["scenario", "status"] + [c for c in group if c in ctx["metric_columns"]
                                         and any(r.get(c) not in (None, "") for r in mrows)]
        rows, cls = [], {}
        for i, row in enumerate(mrows):
            rows.append([_fmt_cell(row.get(c)) for c in cols])
            cls[i] = {1: row.get("status", "")}
        parts.append(f"<p class='small'><b>{title}</b></p>" + _table([_head(c) for c in cols], rows, cls, "metrics"))
    failed = [r for r in mrows if r.get("status") != "ok"]
    if failed:
        parts.append("<ul class='small'>" + "".join(
            f"<li><b>{html.escape(r['scenario'])}</b> ({html.escape(r['status'])}"
            + (f" at t = {_fmt_cell(r['div_t'])} s, {html.escape(str(r.get('div_channel') or ''))} = "
               f"{_fmt_cell(r.get('div_value'))}" if r.get("div_t") not in (None, "") else "")
            + f"): {html.escape(r.get('message', ''))}</li>" for r in failed) + "</ul>")
    parts.append("<p class='small'>rms_e_final, max_abs_e_final, e_ss (the mean of e): over the final window "
                 "(<code>simulation.metric_window</code>, 2 s, or the whole run if shorter). settling_time: |e| within 2 % "
                 "of its largest value from then on. tv_u: total variation of u over every engine step. wall_time: the "
                 "stepping only; compile_time: generating and compiling the loop's kernels (or loading them from the "
                 "cache) on the first use in the process — never part of wall_time.</p>")
    return parts


def _figure_sections(ctx: dict) -> list:
    """The chapter's figures, redrawn, and the comparisons."""
    parts = ["<h2 id='figures'>Figures 4.1–4.21 (redrawn)</h2><div class='grid'>"]
    for num, path, caption in ctx["paper_figures"]:
        parts.append(_figure(path, f"Fig. 4.{num}. {caption}"))
    parts.append("</div>")
    parts.append("<h2 id='comparisons'>Comparisons (not in the chapter)</h2><div class='grid'>")
    for stem, path, title in ctx["comparison_figures"]:
        parts.append(_figure(path, title))
    parts.append("</div>")
    return parts


def _extras_sections(ctx: dict) -> list:
    """The canonical LuGre experiments (figures and numbers) and the friction-model characteristics."""
    parts = []
    for key, title, anchor in (("experiments", "Canonical LuGre experiments", "experiments"),
                               ("models", "Friction-model characteristics (Section 2, GMS) and presliding memory", "models")):
        parts.append(f"<h2 id='{anchor}'>{title}</h2>")
        items = ctx.get(key)
        if items is None:
            parts.append("<p class='small'>Skipped (<code>--no-extras</code>).</p>")
            continue
        bad = [r for r in items if r.get("status") != "ok"]
        for r in bad:
            parts.append(f"<p class='warn'>{html.escape(r['name'])}: {html.escape(r.get('status', ''))} — "
                         f"{html.escape(r.get('message', ''))}</p>")
        parts.append("<div class='grid'>")
        for r in items:
            if r.get("figure"):
                parts.append(_figure(r["figure"], f"{r['name']} ({r.get('wall_time_s', 0):.1f} s)"))
        parts.append("</div>")
        if key == "experiments":
            parts.append("<div class='grid'>")
            for r in items:
                if r.get("status") == "ok" and isinstance(r.get("result"), dict):
                    parts.append(f"<div><p class='small'><b>{html.escape(r['name'])}</b></p>"
                                 f"{_experiment_table(r['result'])}</div>")
            parts.append("</div>")
    return parts


def _how_section(ctx: dict) -> list:
    """How this was produced: command, date, versions, timing, and each run's settings and times."""
    parts = ["<h2 id='how'>How this was produced</h2>"]
    out_dir = Path(ctx["out_dir"])
    parts.append(f"<p>Command: <code>{html.escape(ctx['command'])}</code><br>Date: {html.escape(ctx['date'])}<br>"
                 f"Output folder: <code>{html.escape(out_dir.name)}</code><br>"
                 f"Versions: {html.escape(', '.join(f'{k} {v}' for k, v in ctx['versions'].items()))}<br>"
                 f"Horizon override (--t-end): {html.escape(str(ctx['t_end']))}<br>"
                 f"Total simulation wall time: {ctx['timing']['simulation_s']:.2f} s "
                 f"(sum over scenarios {ctx['timing']['simulation_cpu_s']:.2f} s, {ctx['timing']['jobs']} job(s)); "
                 f"figures (plotting): "
                 f"{ctx['timing']['plotting_s']:.2f} s; experiments and model plots: "
                 f"{ctx['timing']['extras_s']:.2f} s; total: {ctx['timing']['total_s']:.2f} s.</p>")
    runs = ctx["runs"]
    rows = []
    for name, r in runs.items():
        sim = r.settings.get("simulation", {})
        ctl = r.settings.get("controller", {})
        res = r.result if r.finished else None
        rows.append([name, r.status,
                     _fmt_cell(res.metrics.get("wall_time_s")) if res is not None else "",
                     _fmt_cell(res.info.get("compile_time_s")) if res is not None else "",
                     f"{r.wall_time_s:.3g}",
                     ", ".join(f"{k}={_fmt_cell(v)}" for k, v in sim.items()),
                     ", ".join(f"{k}={_fmt_cell(v)}" for k, v in ctl.items()),
                     r.message[:200]])
    parts.append(_table(["scenario", "status", "wall time (s)", "compile time (s)", "call (s)", "simulation settings",
                         "controller", "message"], rows, {i: {1: r.status} for i, r in enumerate(runs.values())}))
    parts.append("<p class='small'>wall time: the stepping of the simulation (the metric <code>wall_time_s</code>); "
                 "compile time: generating and compiling its loop (or loading it from numba's cache), on the first "
                 "use of a structure in the process — never included in the wall time; call: the whole "
                 "<code>simulate</code> call, both and the set-up.</p>")
    return parts


def _fmt_cell(v) -> str:
    if v is None or v == "":
        return ""
    if isinstance(v, bool):
        return str(v)
    if isinstance(v, float):
        return f"{v:.4g}"
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_fmt_cell(x) for x in v) + "]"
    return str(v)
