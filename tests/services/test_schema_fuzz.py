"""Schema fuzzing of a real ``vsl-sp serve`` with Schemathesis (bounded, seeded).

Every operation of the app's own OpenAPI document gets ``MAX_EXAMPLES``
generated requests (Hypothesis derandomized: the same cases every run); a
5xx, a response that breaks its documented schema, or an undocumented
content type fails the test. The server has an API key (sent with every
case) and every sub-action of the primitive registry stored as a skill: the
skill-name enum of the document is that registry, so every generated skill
name is a real DMP and rollouts run for real (with names drawn from a free
string, almost every case was a 404 and the rollout divergence of issue 14
went unseen).
"""

from __future__ import annotations

import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import httpx
import numpy as np
import pytest
import schemathesis
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis.errors import Unsatisfiable
from schemathesis import GenerationMode
from schemathesis.checks import not_a_server_error
from schemathesis.core.failures import FailureGroup
from schemathesis.specs.openapi.checks import (
    content_type_conformance,
    response_schema_conformance,
)

from services.local import start_serve, stop
from vsl_sp.execution import SubAction

pytestmark = [pytest.mark.slow, pytest.mark.sim]

#: Generated requests per operation and mode ...
MAX_EXAMPLES = 8

#: ... except for operations that run the simulator for seconds per request (fewer), and
#: the rollout: milliseconds a case, and its 5xx region (a dt large enough for the DMP to
#: diverge, yet small enough to leave several samples) is narrow. With the divergence check
#: of services.skills removed, 100 seeded cases found 500s; 8 and 40 found none.
EXAMPLES_BY_OPERATION = {
    "POST /skills/teach": 2,
    "POST /plans/{plan_id}/executions": 4,
    "POST /skills/{name}/rollout": 100,
}

KEY = "fuzz-key"
AUTH = {"Authorization": f"Bearer {KEY}"}


@pytest.fixture(scope="module")
def fuzz_server(tmp_path_factory: pytest.TempPathFactory) -> Iterator[str]:
    tmp: Path = tmp_path_factory.mktemp("fuzz")
    proc, url = start_serve(
        tmp,
        env={"VSL_SP_API_KEY": KEY, "VSL_SP_MAX_LIVE_SCENES": "4"},
        log=tmp / "serve.log",
    )
    try:
        t = np.linspace(0.0, 1.0, 101)
        x = 0.1 * (10 * t**3 - 15 * t**4 + 6 * t**5)
        traj = [[[0.3 + float(v), -0.1, 0.05] for v in x]] * 3
        for sub in SubAction:
            r = httpx.post(
                f"{url}/skills/{sub.value}/demonstrations",
                json={"dt": 0.01, "trajectories": traj},
                headers=AUTH,
                timeout=30,
            )
            assert r.status_code == 201, r.text
        yield url
    finally:
        stop(proc)
        log = (tmp / "serve.log").read_text(errors="replace")
        assert "Traceback" not in log, log[-4000:]


def test_no_5xx_and_responses_match_the_schema(fuzz_server: str) -> None:
    """Positive and negative cases for every operation; all failures are reported together.

    (Schemathesis' pytest plugin does not run under pytest 9, so the cases
    come from each operation's Hypothesis strategy.)
    """
    api = schemathesis.openapi.from_url(f"{fuzz_server}/openapi.json")
    checks = [not_a_server_error, response_schema_conformance, content_type_conformance]
    failures: dict[str, str] = {}
    n_operations = 0
    for result in api.get_all_operations():
        operation = result.ok()
        n_operations += 1
        for mode in (GenerationMode.POSITIVE, GenerationMode.NEGATIVE):
            label = f"{operation.method.upper()} {operation.path} ({mode.value})"

            key = f"{operation.method.upper()} {operation.path}"

            @settings(
                max_examples=EXAMPLES_BY_OPERATION.get(key, MAX_EXAMPLES),
                derandomize=True,
                deadline=None,
                database=None,
                phases=[Phase.explicit, Phase.generate],
                suppress_health_check=list(HealthCheck),
            )
            @given(case=operation.as_strategy(generation_mode=mode))
            def run(case: Any) -> None:
                case.call_and_validate(headers=AUTH, timeout=120, checks=checks)

            t0 = time.perf_counter()
            try:
                run()
            except Unsatisfiable:  # nothing to negate (no parameters, or only free strings)
                assert mode is GenerationMode.NEGATIVE, label
            except (Exception, FailureGroup) as exc:  # a FailureGroup is a BaseExceptionGroup
                failures[label] = f"{type(exc).__name__}: {str(exc)[:1500]}"
            print(f"{label}: {time.perf_counter() - t0:.1f} s")
    assert n_operations >= 20
    assert not failures, "\n\n".join(f"{k}:\n{v}" for k, v in failures.items())
