"""The random baseline (cga.experiments.baseline)."""

from __future__ import annotations

import pytest

from cga.experiments.baseline import merge_baselines, random_baseline
from cga.experiments.experiment import replace_config
from tests.helpers import small_experiment

SMALL = small_experiment()


def test_a_random_baseline_in_parts_is_the_whole_baseline() -> None:
    config = replace_config(SMALL, baseline_programs=700)
    whole = random_baseline("2", 1, config)
    parts = [random_baseline("2", 1, config, part=(i, 5)) for i in range(5)]
    assert sum(p.programs for p in parts) == 700 and len({p.best for p in parts}) > 1
    assert merge_baselines(parts) == [whole]
    with pytest.raises(ValueError):
        random_baseline("2", 1, config, part=(5, 5))

