import numpy as np
import pytest

from floorsight.errors import InvalidParameterError
from floorsight.vision import edges as ed


def step_image() -> np.ndarray:
    img = np.zeros((20, 30), np.uint8)
    img[:, 15:] = 200
    return img


def test_sobel_of_a_step_peaks_on_the_edge():
    gx = ed.sobel(step_image(), "x")
    peak_cols = np.argmax(np.abs(gx), axis=1)
    assert set(peak_cols.tolist()) <= {14, 15}
    assert np.abs(ed.sobel(step_image(), "y")).max() == 0


def test_filter2d_kernel_equals_opencv_sobel():
    rng = np.random.default_rng(3)
    img = rng.integers(0, 256, (25, 31, 3), dtype=np.uint8)
    for axis in ("x", "y"):
        assert np.allclose(ed.sobel_filter2d(img, axis), ed.sobel(img, axis), atol=1e-3)


def test_gradient_orientation_points_across_the_edge():
    mag, ang = ed.gradient(step_image().T)  # horizontal edge, brighter below
    r = int(np.argmax(mag[:, 10]))
    assert r in (14, 15)
    assert ang[r, 10] == pytest.approx(np.pi / 2)


def test_canny_marks_the_step():
    e = ed.canny(step_image(), 50, 150)
    assert e.dtype == np.uint8
    assert set(np.nonzero(e[10])[0].tolist()) <= {14, 15} and e[10].max() == 255


def test_bad_edge_parameters():
    with pytest.raises(InvalidParameterError, match="LOW <= HIGH"):
        ed.canny(step_image(), 200, 100)
    with pytest.raises(InvalidParameterError, match="axis"):
        ed.sobel(step_image(), "z")
    with pytest.raises(InvalidParameterError, match="ksize"):
        ed.sobel(step_image(), "x", 4)
