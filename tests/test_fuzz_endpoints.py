"""Every receiving endpoint takes random and mutated MAVLink frames without failing, and valid
traffic gets through afterwards: hypothesis properties, small budgets (the default test run).

The endpoints and the mutations are the ones ``bench/fuzz.py`` runs a million inputs through
(``bench/fuzz_targets.py``, ``mavlink_dialect.forge``): the SITL vehicle's API and GCS links, the
companion's Cobot, GCS and serial (pseudo-terminal) links, the GCS's decoder (plain and signed)
and session, a corrupted ``.tlog`` into replay, mission files. An example is a list of inputs,
each raw bytes or a seed for one structured mutation of a valid frame (or tlog, or mission file);
one endpoint is built per test and fed every example, then checked.
"""

from __future__ import annotations

import random
import sys
from collections.abc import Iterator
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "bench"))
import fuzz_targets

EXAMPLES = {"sitl_api": 60, "sitl_gcs": 40, "replay": 40, "mission": 60}  # the rest: 120 each
Input = bytes | int
inputs = st.lists(st.one_of(st.binary(max_size=400), st.integers(0, 2**32)), min_size=1, max_size=12)


@pytest.fixture(scope="module", params=sorted(fuzz_targets.TARGETS))
def target(request: pytest.FixtureRequest) -> Iterator[fuzz_targets.Target]:
    t = fuzz_targets.TARGETS[request.param]()
    yield t
    t.close()


def test_endpoint_takes_fuzzed_frames_then_valid_traffic(target: fuzz_targets.Target) -> None:
    seeds = target.seeds() or [fuzz_targets.forge.random_frame(random.Random(0))]

    @settings(
        max_examples=EXAMPLES.get(target.name, 120),
        deadline=None,
        database=None,
        suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
    )
    @given(inputs)
    def prop(batch: list[Input]) -> None:
        for item in batch:
            data = item if isinstance(item, bytes) else target.mutate(random.Random(item), seeds)
            target.feed(data)

    prop()
    target.check()
