"""Plots of cga.view.report that no command test covers on its own."""

from __future__ import annotations

import io

import numpy as np
from matplotlib import image

from cga.view.report import render_policy


def test_a_policy_map_shows_the_clear_and_the_bumped_readings_apart() -> None:
    table = np.zeros(101 * 101 * 2, dtype=np.int8)
    table[1::2] = 8
    png = render_policy(table, "test")
    assert png[:8] == b"\x89PNG\r\n\x1a\n"
    pixels = image.imread(io.BytesIO(png))
    left, right = pixels[:, : pixels.shape[1] * 2 // 5], pixels[:, pixels.shape[1] * 2 // 5: pixels.shape[1] * 4 // 5]
    # the clear map is all "A rev C rev" (dark red), the bumped one all "A fwd C fwd" (dark green)
    def share(part: np.ndarray, rgb: tuple[float, float, float]) -> float:
        return float((np.abs(part[..., :3] - np.array(rgb)).max(axis=-1) < 0.05).mean())

    assert share(left, (0x7F / 255, 0, 0)) > 0.3 and share(left, (0, 0x68 / 255, 0x37 / 255)) < 0.03
    assert share(right, (0, 0x68 / 255, 0x37 / 255)) > 0.3 and share(right, (0x7F / 255, 0, 0)) < 0.03
