"""Regression tier: the current code reproduces the stored final states of small runs
(tests/regression/cases.py), so a refactor that changes the answer is caught."""

import numpy as np
import pytest
from cases import ATOL, CASES, final_state, stored


@pytest.mark.parametrize("case", sorted(CASES))
def test_reproduces_stored_state(case, tmp_path):
    ref = stored(case)
    now = final_state(case, tmp_path)
    assert now["time"] == pytest.approx(float(ref["time"]), abs=1e-12)
    for v in ("x", "y", "u", "v"):
        diff = float(np.abs(now[v] - ref[v]).max())
        assert diff <= ATOL, (f"{case}: {v} differs from the stored state by {diff:.3g}; "
                              "regenerate with python tests/regression/cases.py only if the "
                              "change of answer is intended")
    # p is float32 in the file: compare to its resolution
    for v in ("p", "solid_p"):
        np.testing.assert_allclose(now[v], ref[v], rtol=1e-6, atol=1e-3)
