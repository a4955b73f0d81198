"""The simulator's landing maps (``sim.arm.LANDING``) agree with a fresh measurement."""

from __future__ import annotations

import numpy as np
import pytest

from sim.arm import LANDING, measure_landing
from sim.kinesthetic import teach
from vsl_sp.execution.primitives import PrimitiveLibrary

pytestmark = [pytest.mark.sim, pytest.mark.slow]


def test_the_stored_landing_maps_match_a_new_measurement() -> None:
    """Measured again (other cube positions) under the library they were measured for."""
    library = PrimitiveLibrary().learn(teach(5, 17))
    measured = {lz.action: lz for lz in measure_landing(library, seed=3)}
    stored = {lz.action: lz for lz in LANDING}
    assert set(measured) == set(stored) == {"push", "pull", "slide"}
    for action, lz in stored.items():
        got = measured[action]
        # the share of the sideways travel the cube follows, and its drift
        assert got.matrix[1][1] == pytest.approx(lz.matrix[1][1], abs=0.12), action
        assert np.allclose(got.offset, lz.offset, atol=0.006), action
    # pushes and pulls carry the cube well short of a commanded sideways travel: a
    # refinement that ignored it would plan diagonals to where the cubes do not go
    assert max(measured[a].matrix[1][1] for a in ("push", "pull")) < 0.8
