import numpy as np
import pytest

from floorsight.errors import InvalidParameterError
from floorsight.vision.crop import bottom_band, centre_crop, parse_size, roi


def test_course_style_centre_crop_maps_back_to_full_pixels():
    img = np.zeros((1080, 1920, 3), np.uint8)
    part, box = centre_crop(img, 1920 - 400, 400)
    assert part.shape == (400, 1520, 3)
    assert (box.x, box.y) == (200, 340)
    assert box.to_full(0, 0) == (200.0, 340.0)


def test_bottom_band_by_rows_and_fraction():
    img = np.zeros((100, 40), np.uint8)
    img[90:] = 1
    band, box = bottom_band(img, 10)
    assert band.sum() == 400 and box.y == 90
    band, box = bottom_band(img, 0.25)
    assert band.shape == (25, 40)


def test_crop_larger_than_image_is_a_clear_error():
    img = np.zeros((48, 64), np.uint8)
    with pytest.raises(InvalidParameterError, match="64x48"):
        centre_crop(img, 65, 10)
    with pytest.raises(InvalidParameterError, match="does not fit"):
        roi(img, 60, 0, 10, 10)
    with pytest.raises(InvalidParameterError, match="fraction"):
        bottom_band(img, 1.5)


def test_parse_size():
    assert parse_size("240X400") == (240, 400)
    with pytest.raises(InvalidParameterError, match="WIDTHxHEIGHT"):
        parse_size("240")
