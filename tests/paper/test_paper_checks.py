"""Every paper check runs at its quick size and returns a consistent CheckResult.

The smoke test covers every ``paper_checks/check_*.py`` (including checks other
modules add); the specific tests pin what the scaling-law checks must find:
the verdict of each erratum, and PASS where the paper's statement holds.
"""

from __future__ import annotations

import functools
import importlib
import json
import math
from pathlib import Path

import pytest

from crlb.paper._harness import VERDICTS, CheckResult, discover


@functools.cache
def run(name: str) -> CheckResult:
    """Each check once per test session (quick size, no output directory)."""
    return importlib.import_module(f"crlb.paper.checks.{name}").main(quick=True, out=None)


def rows(name: str, *words: str):
    """Rows of check ``name`` whose claim contains every word."""
    found = [r for r in run(name).rows if all(w in r.claim for w in words)]
    assert found, f"{name}: no row with {words}"
    return found


@pytest.mark.parametrize("name", discover())
def test_every_check_runs_quick_and_passes(name):
    result = run(name)
    assert isinstance(result, CheckResult)
    assert result.name == name
    assert result.rows, "a check without rows checks nothing"
    for r in result.rows:
        assert r.verdict in VERDICTS
        assert r.claim
        assert isinstance(r.gap, float)
        if r.verdict == "ERRATUM":
            assert r.note, f"{r.claim}: an ERRATUM must give the evidence"
    failed = [r.claim for r in result.rows if r.verdict == "FAIL"]
    assert not failed, failed
    assert result.to_markdown().count("\n") == len(result.rows) + 1


def test_check_writes_artifacts(tmp_path):
    res = importlib.import_module("crlb.paper.checks.check_fig5a").main(quick=True, out=tmp_path)
    assert (tmp_path / "check_fig5a.md").read_text().startswith("| claim |")
    assert len(res.artifacts) == 2


def test_separation_and_heterogeneous_hold():
    for name in ("check_separation", "check_heterogeneous"):
        assert run(name).verdict == "PASS"
    (single,) = rows("check_heterogeneous", "single-g")
    assert single.paper > 5.0  # one g for both classes is rejected


def test_fig5a_findings():
    for tau in ("1", "3", "5"):
        (row,) = rows("check_fig5a", "alpha = 0.9", "ex-Gaussian", f"tau = {tau})")
        assert row.verdict == "PASS"
        (low,) = rows("check_fig5a", "alpha = 0.2", f"tau = {tau})")
        assert low.verdict == "PASS" and low.exact < low.paper
    # at tau = 3 the equal-moment Gaussian NLOS is more than 10% away at alpha = 0.9
    (gm,) = rows("check_fig5a", "alpha = 0.9", "(Gaussian NLOS, tau = 3)")
    assert gm.verdict == "ERRATUM" and gm.gap > 0.1


def test_fig5b_findings():
    for r in rows("check_fig5b", "g'(alpha)"):
        assert r.verdict == "PASS"  # three independent routes to g'
    for r in rows("check_fig5b", "literal"):
        assert r.verdict == "ERRATUM" and abs(r.exact) < 1e-12  # g'(0) = 0
    for r in rows("check_fig5b", "LOS helps most at low alpha"):
        assert r.verdict == "ERRATUM" and r.exact < r.paper
    for r in rows("check_fig5b", "sharply at high alpha"):
        assert r.verdict == "PASS"


def test_anchor_law_findings():
    for r in rows("check_anchor_law", "torus: Theorem 2"):
        assert r.verdict == "PASS"
        assert r.paper <= r.exact * (1 + r.tol)  # Jensen: the law is below the exact mean
    (slope,) = rows("check_anchor_law", "slope")
    assert slope.verdict == "PASS"
    for words in (("erratum 1",), ("erratum 2:",), ("erratum 2b",)):
        (r,) = rows("check_anchor_law", *words)
        assert r.verdict == "ERRATUM"
    (stated,) = rows("check_anchor_law", "statement")
    assert stated.verdict == "PASS"
    (route,) = rows("check_anchor_law", "exact route")
    assert route.gap < 1e-9
    disk = rows("check_anchor_law", "square", "pi R^2/A")
    assert disk[-1].verdict == "ERRATUM" and disk[-1].gap > 0.2  # boundary effects


def test_agent_law_findings():
    (m10,) = rows("check_agent_law", "torus, M = 10: Theorem 3")
    assert m10.verdict == "PASS"
    for r in rows("check_agent_law", "corollary vs exact"):
        assert r.verdict == "ERRATUM" and r.paper < r.exact
    (g,) = rows("check_agent_law", "erratum 3")
    assert g.verdict == "ERRATUM" and g.exact == pytest.approx(4.0, rel=1e-10)
    for r in rows("check_agent_law", "information gain"):
        assert r.verdict == "ERRATUM" and r.paper < 0 < r.exact
    (far,) = rows("check_agent_law", "farther apart than 2R")
    assert far.verdict == "ERRATUM" and far.exact == 0.0
    for label in ("3/8", "1/8"):
        (r,) = rows("check_agent_law", label, "within R")
        assert r.verdict == "PASS"
    (m0,) = rows("check_agent_law", "M = 0")
    assert m0.verdict == "ERRATUM" and abs(m0.exact) < 1e-12
    assert not math.isnan(run("check_agent_law").rows[0].exact)


def test_check_result_write_and_check_main(tmp_path, capsys):
    from crlb.paper import Row, check_main

    r = CheckResult("demo", "1 + 1 = 2", [Row("sum", 2.0, 2.0)])
    paths = r.write(tmp_path / "new")  # creates the directory
    assert [p.name for p in paths] == ["demo.md", "demo.json"]
    assert paths[0].read_text() == r.to_markdown() + "\n"
    assert json.loads(paths[1].read_text())["verdict"] == "PASS"
    assert r.artifacts == [str(p) for p in paths]
    mod = importlib.import_module("crlb.paper.checks.check_symbolic_anchor_law")
    res = check_main(mod.main, ["--quick", "--out", str(tmp_path)])
    assert res.name == "check_symbolic_anchor_law" and len(res.artifacts) == 2
    assert capsys.readouterr().out.startswith(f"[{res.verdict}] check_symbolic_anchor_law")
    with pytest.raises(SystemExit):
        check_main(mod.main, ["--help"])
    assert "Theorem 2 (scaling law for anchors)" in capsys.readouterr().out  # the docstring


def test_save_figure_and_figure_main(tmp_path, capsys):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from crlb.paper.figures import figure_main
    from crlb.plotting import DPI, DRAFT_DPI, save_figure

    for draft, dpi in ((False, DPI), (True, DRAFT_DPI)):
        fig = plt.figure(figsize=(2.0, 1.0))
        png, pdf = save_figure(fig, tmp_path / "sub", f"f{dpi}", draft=draft)
        assert not plt.fignum_exists(fig.number)  # closed
        width = int.from_bytes(png.read_bytes()[16:20], "big")  # PNG IHDR width [px]
        assert width == 2 * dpi and pdf.read_bytes()[:5] == b"%PDF-"
    mod = importlib.import_module("crlb.paper.figures.fig_5a")
    paths = figure_main(mod.main, [str(tmp_path), "--quick"])
    assert capsys.readouterr().out.split() == [str(p) for p in paths]


def test_score_moments_pool_the_per_sample_statistics():
    """check_separation's pooled sums give the per-sample means and standard errors of the
    former direct route (ddof = 1), on the same scores."""
    import numpy as np

    from crlb.paper.checks.check_separation import NOISE, ScoreMoments, network, score_samples

    G = network("range")
    scores = score_samples(G, {"range": NOISE["range"]}, 500, rng=1)
    P = (scores[:, :, None] * scores[:, None, :]).reshape(500, -1)
    halves = [P[:200], P[200:]]  # two units
    mom = ScoreMoments(500, sum(h.sum(0) for h in halves), sum(h.T @ h for h in halves))
    W = np.arange(36.0).reshape(6, 6)
    per = np.einsum("si,ij,sj->s", scores, W, scores)
    m, se = mom.linear(W)
    assert m == pytest.approx(per.mean(), rel=1e-12)
    assert se == pytest.approx(per.std(ddof=1) / np.sqrt(500), rel=1e-9)  # cancellation
    prod = scores[:, :, None] * scores[:, None, :]
    F = np.eye(6)
    iu = np.triu_indices(6)
    z = np.abs(prod.mean(0) - F)[iu] / (prod.std(0, ddof=1)[iu] / np.sqrt(500))
    assert mom.compare(F)["max_z"] == pytest.approx(z.max(), rel=1e-9)


def test_rows_are_read_only_and_results_compare_by_identity():
    import dataclasses

    from crlb.paper import Reproduction, Row

    row = Row("sum", 2.0, 2.0, tol=1e-12)
    assert row.verdict == "PASS"
    with pytest.raises(dataclasses.FrozenInstanceError):
        row.verdict = "FAIL"
    twin = Row("sum", 2.0, 2.0, tol=1e-12)
    assert row == row and row != twin and len({row, twin}) == 2
    a, b = CheckResult("demo", "c", [row]), CheckResult("demo", "c", [row])
    assert a == a and a != b and len({a, b}) == 2
    r1, r2 = Reproduction(out=Path("x"), checks=[]), Reproduction(out=Path("x"), checks=[])
    assert r1 == r1 and r1 != r2 and len({r1, r2}) == 2


def test_quiet_checks_show_no_progress_bar(monkeypatch):
    from types import SimpleNamespace

    from crlb._lib import progress
    from crlb.paper import Row, run_checks
    from crlb.paper import _harness as harness

    seen = []

    def main(quick, out):
        seen.append(progress.shown(True))
        return CheckResult("fake", "c", [Row("r", 1.0, 1.0)])

    monkeypatch.setattr(harness.importlib, "import_module", lambda name: SimpleNamespace(main=main))
    run_checks(names=["fake"], quiet=True)
    run_checks(names=["fake"], quiet=False)
    assert seen == [False, True]  # quiet (crlb check --json) silences every bar
