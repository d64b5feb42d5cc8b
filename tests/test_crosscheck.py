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
