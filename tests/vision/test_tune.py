import numpy as np
import pytest

from floorsight.errors import InvalidParameterError
from floorsight.vision.color import hsv_mask
from floorsight.vision.tune import circular_hue_mean, suggest_hsv_range


def test_suggestion_for_red_wraps_and_covers_the_region(red_disc_image):
    img, (cx, cy), r = red_disc_image
    region = img[cy - 15 : cy + 15, cx - 15 : cx + 15].copy()
    rng = suggest_hsv_range(region)
    assert rng.wraps
    m = hsv_mask(img, rng)
    disc = (m > 0).sum()
    assert disc == pytest.approx(np.pi * r * r, rel=0.05)   # whole disc, not the grey


def test_suggestion_is_robust_to_a_few_outliers():
    img = np.zeros((20, 20, 3), np.uint8)
    img[:] = (255, 0, 0)           # blue, hue 120
    img[0, :3] = (0, 255, 0)       # 3 green pixels (< 2 %)
    rng = suggest_hsv_range(img, percentile=2.0, hue_margin=3)
    assert 115 <= rng.lower[0] <= 120 <= rng.upper[0] <= 125


def test_circular_mean():
    assert circular_hue_mean(np.array([178, 2])) == pytest.approx(0, abs=1e-6)
    assert circular_hue_mean(np.array([170, 176])) == pytest.approx(173)
    assert circular_hue_mean(np.array([30, 40])) == pytest.approx(35)


def test_empty_region_is_an_error():
    img = np.zeros((4, 4, 3), np.uint8)
    with pytest.raises(InvalidParameterError, match="no pixels"):
        suggest_hsv_range(img, np.zeros((4, 4), np.uint8))
