"""Depth arithmetic against exact rationals, and metrics on hand-built cases."""
from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import pytest

from models.depth import DEPTH_BITS, FB_BITS, INVALID_DEPTH, depth_from_disparity, depth_scalar
from models.metrics import bad_pixel_rate, density, mean_abs_error, mismatches, score


def exact_depth(d16: int, fb: int) -> int:
    if d16 <= 0:
        return INVALID_DEPTH
    z = Fraction(16 * fb, d16)
    rounded = math.floor(z + Fraction(1, 2))
    return min(rounded, 2**DEPTH_BITS - 1)


@pytest.mark.parametrize("fb", [0, 1, 7, 1000, 123457, 2**FB_BITS - 1])
def test_depth_corner_cases(fb):
    ds = [-16, -1, 0, 1, 2, 15, 16, 17, 1008, 2047, 2**15 - 1]
    got = depth_from_disparity(np.array(ds, dtype=np.int64), fb)
    assert [int(v) for v in got] == [exact_depth(d, fb) for d in ds]
    assert [depth_scalar(d, fb) for d in ds] == [exact_depth(d, fb) for d in ds]


def test_depth_random_against_fractions():
    seed = 20261212
    print(f"seed={seed}")
    rng = np.random.default_rng(seed)
    d = rng.integers(-16, 2**15, 5000)
    fb = int(rng.integers(0, 2**FB_BITS))
    got = depth_from_disparity(d, fb)
    assert all(int(g) == exact_depth(int(x), fb) for g, x in zip(got, d, strict=True))


def test_depth_saturates_and_rejects_bad_fb():
    assert depth_scalar(1, 2**FB_BITS - 1) == 2**DEPTH_BITS - 1
    with pytest.raises(ValueError):
        depth_from_disparity(np.array([16]), 2**FB_BITS)


def test_metrics_hand_built():
    gt = np.array([[1.0, 2.0, np.nan, 4.0]])
    disp = np.array([[16, 2 * 16 + 9, 80, -16]], dtype=np.int16)  # exact, +0.5625 px, unknown gt, invalid
    assert bad_pixel_rate(disp, gt, 0.5) == pytest.approx(2 / 3)
    assert bad_pixel_rate(disp, gt, 1.0) == pytest.approx(1 / 3)
    assert density(disp) == pytest.approx(3 / 4)
    assert mean_abs_error(disp, gt) == pytest.approx((0 + 0.5625) / 2)
    mask = np.array([[True, False, True, True]])
    assert bad_pixel_rate(disp, gt, 1.0, mask) == pytest.approx(1 / 2)
    assert mismatches(disp, disp) == 0
    other = disp.copy()
    other[0, 1] += 1
    assert mismatches(disp, other) == 1
    s = score(disp, None)
    assert s["bad_1px"] is None and s["density"] == pytest.approx(0.75)
    assert score(disp, gt)["bad_1px"] == pytest.approx(1 / 3)


def test_bad_among_valid_ignores_holes():
    from models.metrics import bad_among_valid

    gt = np.array([[1.0, 2.0, 3.0, np.nan]])
    disp = np.array([[16, 64, -16, 48]], np.int16)      # right, off by 2 px, a hole, no ground truth
    assert bad_among_valid(disp, gt, 1.0) == 0.5
    assert bad_among_valid(np.full((1, 4), -16, np.int16), gt, 1.0) is None
