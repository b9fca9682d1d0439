import cv2
import numpy as np
import pytest

from floorsight.errors import InvalidImageError
from floorsight.vision.blobs import find_blobs, largest_blob, mask_centroid
from floorsight.vision.crop import centre_crop


def disc_mask(cx: float, cy: float, r: float, shape=(200, 300)) -> np.ndarray:
    """An anti-alias-free disc with a sub-pixel centre, drawn by distance."""
    yy, xx = np.mgrid[: shape[0], : shape[1]]
    return (((xx - cx) ** 2 + (yy - cy) ** 2) <= r * r).astype(np.uint8) * 255


@pytest.mark.parametrize("cx, cy", [(100.3, 80.7), (57.5, 120.25), (210.9, 40.1)])
def test_centroid_within_half_a_pixel_of_the_true_centre(cx, cy):
    blob = largest_blob(disc_mask(cx, cy, 17.0))
    assert blob is not None
    assert abs(blob.cx - cx) < 0.5 and abs(blob.cy - cy) < 0.5
    assert blob.area == pytest.approx(np.pi * 17.0**2, rel=0.02)


def test_blobs_are_sorted_and_filtered_by_area():
    m = disc_mask(50, 50, 20) | disc_mask(200, 100, 5)
    blobs = find_blobs(m)
    assert len(blobs) == 2 and blobs[0].area > blobs[1].area
    assert len(find_blobs(m, min_area=200)) == 1
    x, y, w, h = blobs[0].bbox
    assert (x, y, w, h) == (30, 30, 41, 41)
    assert blobs[0].contour.shape[1] == 2


def test_empty_mask_is_no_blob_not_a_division_by_zero():
    empty = np.zeros((10, 10), np.uint8)
    assert largest_blob(empty) is None
    assert mask_centroid(empty) is None
    assert find_blobs(empty) == []


def test_blob_in_crop_shifts_back_to_full_image():
    m = np.zeros((100, 100), np.uint8)
    cv2.rectangle(m, (60, 40), (69, 49), 255, -1)
    part, box = centre_crop(m, 50, 50)
    blob = largest_blob(part)
    full = blob.shifted(box)
    assert (full.cx, full.cy) == pytest.approx((64.5, 44.5))
    assert full.bbox == (60, 40, 10, 10)


def test_mask_must_be_single_channel():
    with pytest.raises(InvalidImageError, match="single-channel"):
        find_blobs(np.zeros((5, 5, 3), np.uint8))
    with pytest.raises(InvalidImageError, match="uint8 or bool"):
        find_blobs(np.zeros((5, 5), np.float32))
