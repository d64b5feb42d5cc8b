"""Fast subset of the validation suite (the full one: python -m validation)."""

import pytest

from gearmbs.crosscheck import TOL_ADAPTIVE, TOL_RK4, cases, run_case


@pytest.mark.parametrize("case", cases(quick=True), ids=lambda c: c.name)
def test_validation_case(case):
    variants = (("1d", "symbolic"), ("3d", "python")) if not case.chaotic else (("1d", "symbolic"),)
    res, _ = run_case(case, variants=variants)
    assert res.passed, res
    if not case.chaotic:
        assert max(res.errors_rk4.values()) <= TOL_RK4
        assert res.invariants["exudyn vs adaptive"] <= TOL_ADAPTIVE


def test_suite_writes_report(tmp_path, monkeypatch):
    import gearmbs.crosscheck as cc

    monkeypatch.setattr(
        cc, "cases", lambda quick=False: [c for c in cases(quick=True) if c.name == "contact"]
    )
    results = cc.run_suite(tmp_path, quick=True, log=lambda *a: None)
    assert [r.name for r in results] == ["contact"] and results[0].passed
    report = (tmp_path / "report.md").read_text()
    assert "| contact | periodic |" in report and "| pass |" in report
    assert (tmp_path / "contact.png").stat().st_size > 0
    assert (tmp_path / "results.json").exists()
