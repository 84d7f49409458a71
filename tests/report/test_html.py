"""Report page pieces: TeX → HTML, the errata summary table, embedded images, optional extras."""
from __future__ import annotations

from pathlib import Path

import pytest

from frictionlab.report import extras
from frictionlab.report.html import _split_row, errata_summary_html, img_tag, tex_to_html
from frictionlab.report.pipeline import errata_path


def test_tex_to_html():
    assert tex_to_html(r"\rho = \sigma_1^3\alpha_m/\sigma_0") == \
        "ρ = σ<sub>1</sub><sup>3</sup>α<sub>m</sub>/σ<sub>0</sub>"
    assert tex_to_html(r"\hat\sigma_2\dot x") == "σ̂<sub>2</sub>ẋ"
    assert tex_to_html(r"\frac m{\sigma_1}") == "m/(σ<sub>1</sub>)"
    assert tex_to_html(r"\lvert\dot x\rvert < 1") == "|ẋ| &lt; 1"


def test_split_row_keeps_pipes_in_math():
    assert _split_row(r"| 1 | $\lvert z\rvert$ and $|x|$ | a \| b |") == ["1", r"$\lvert z\rvert$ and $|x|$", "a | b"]


def test_errata_summary_from_repo_and_missing(tmp_path):
    p = errata_path()
    html = errata_summary_html(p)
    if p.is_file():
        assert "<table" in html and "(3.9)" in html and "ρ" in html
    missing = errata_summary_html(tmp_path / "nope.md")
    assert "not found" in missing and "<table" not in missing
    (tmp_path / "e.md").write_text("# E\n\n## Summary\n\n| # | Eq. |\n|---|---|\n| 1 | $\\alpha$ |\n\n---\n")
    # the math is typeset by the embedded KaTeX from data-tex; the text α is the fallback inside the span
    assert '<td><span class="m" data-tex="\\alpha">α</span></td>' in errata_summary_html(tmp_path / "e.md")


def test_img_tag_embeds(tmp_path):
    p = tmp_path / "a.png"
    p.write_bytes(b"\x89PNG\r\n\x1a\nxyz")
    assert img_tag(p).startswith('<img alt="" src="data:image/png;base64,iVBORw0KGgp')


def test_extras_failures_are_recorded(tmp_path, monkeypatch):
    import frictionlab.experiments as ex

    def boom(name, out_dir):
        raise RuntimeError(f"{name} broke")

    monkeypatch.setattr(ex, "run_experiment", boom)
    rows = extras.run_experiments(tmp_path)
    assert rows and all(r["status"] == "error" and "broke" in r["message"] for r in rows)
    rows = extras.run_model_plots(tmp_path, names=("coulomb", "no-such-model"))
    assert rows[0]["status"] == "ok" and Path(rows[0]["figure"]).stat().st_size > 1000
    assert rows[1]["status"] == "error" and "no-such-model" in rows[1]["message"]
    rows = extras.run_comparisons(tmp_path, models=("no-such-model",))
    assert rows[0]["status"] == "error" and "no-such-model" in rows[0]["message"]


def test_presliding_memory_comparison_is_an_extra(tmp_path):
    """reproduce's extras draw the nested loops of LuGre, elastoplastic and GMS; the row carries
    each model's numbers: GMS closes the inner loop onto the outer branch (< 1e-6 N), the
    single-state models do not — LuGre 0.35 N, elastoplastic 0.23 N off where it closes
    (measured; tests/models/test_gms.py)."""
    assert extras.COMPARISON_MODELS == ("lugre", "elastoplastic", "gms")
    steps = []
    (row,) = extras.run_comparisons(tmp_path, progress=steps.append)
    assert row["status"] == "ok" and steps == ["presliding memory"]
    assert Path(row["figure"]) == tmp_path / "presliding_memory.png" and Path(row["figure"]).stat().st_size > 40_000
    res = row["result"]
    assert set(res) == {"lugre", "elastoplastic", "gms"}
    assert res["gms"]["wipe_out_max_N"] < 1e-6 < 0.3 < res["lugre"]["closure_N"]
    assert res["elastoplastic"]["closure_N"] == pytest.approx(0.234, abs=0.01)


def test_progress_never_exceeds_its_total():
    from frictionlab.report.pipeline import _Progress

    with _Progress(True) as pg:
        task = pg.add("extras", extras.count())
        for _ in range(extras.count() + 7):
            pg.update(task, item="x", advance=1)
        pg.update(task, item="done", advance=10)
        t = pg._p.tasks[0]
        assert t.completed == t.total == extras.count()


def test_table_cells_never_break_a_number_or_a_name_mid_token():
    """A wide table scrolls (.scroll) instead: no rule that applies to a cell or its code lets
    the browser break inside a token (overflow-wrap:anywhere, word-break:break-all), and the
    cells reset what the body sets."""
    import re

    from frictionlab.report.html import _CSS

    rules = re.findall(r"([^{}]+)\{([^{}]*)\}", _CSS)
    cell = [(sel.strip(), decl) for sel, decl in rules if re.search(r"\b(td|th)\b", sel)]
    assert cell
    for sel, decl in cell:
        assert "anywhere" not in decl and "break-all" not in decl, sel
    assert any("td" in sel.split(",")[0] and "overflow-wrap:normal" in decl for sel, decl in cell)
    assert any(sel == "td code" and "white-space:nowrap" in decl for sel, decl in cell)
    assert ".scroll{max-width:100%;overflow-x:auto}" in _CSS
