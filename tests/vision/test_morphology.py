import numpy as np
import pytest

from floorsight.errors import InvalidParameterError
from floorsight.vision import morphology as mo


def test_top_hat_removes_a_smooth_background_ramp():
    ramp = np.tile(np.linspace(20, 200, 200).astype(np.uint8), (100, 1))
    img = ramp.copy()
    img[45:55, 95:105] = 255  # a small bright item on the ramp
    th = mo.top_hat(img, mo.kernel("ellipse", 15))
    background = np.ones(img.shape, bool)
    background[40:60, 90:110] = False
    assert th[background].max() <= 10           # the ramp is gone
    assert th[50, 100] >= 255 - 120             # the item stays bright


def test_black_hat_finds_dark_detail():
    img = np.full((40, 40), 200, np.uint8)
    img[18:22, 18:22] = 20
    bh = mo.black_hat(img, mo.kernel("rect", 9))
    assert bh[20, 20] == 180 and bh[0, 0] == 0


def test_open_close_erode_dilate():
    m = np.zeros((21, 21), np.uint8)
    m[5:16, 5:16] = 255
    m[0, 0] = 255           # speck
    m[10, 10] = 0           # hole
    k = mo.kernel("rect", 3)
    assert mo.opening(m, k)[0, 0] == 0
    assert mo.closing(m, k)[10, 10] == 255
    assert (mo.erode(m, k) > 0).sum() < (m > 0).sum() < (mo.dilate(m, k) > 0).sum()
    assert mo.morph(m, "gradient", k).max() == 255


@pytest.mark.parametrize("shape", ["rect", "ellipse", "cross"])
@pytest.mark.parametrize("size", [1, 3, 15])
def test_kernels_of_any_odd_size(shape, size):
    k = mo.kernel(shape, size)
    assert k.shape == (size, size) and k[size // 2, size // 2] == 1


def test_bad_kernels_and_ops():
    with pytest.raises(InvalidParameterError, match="odd"):
        mo.kernel("rect", 4)
    with pytest.raises(InvalidParameterError, match="allowed"):
        mo.kernel("star", 3)
    with pytest.raises(InvalidParameterError, match="SHAPE:SIZE"):
        mo.parse_kernel("ellipse")
    with pytest.raises(InvalidParameterError, match="tophat"):
        mo.morph(np.zeros((3, 3), np.uint8), "blur", mo.kernel("rect", 3))
