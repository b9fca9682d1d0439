"""Crops that remember where they came from, so results map back to full-image pixels.

Example:
    >>> import numpy as np
    >>> img = np.zeros((480, 640, 3), np.uint8)
    >>> crop = centre_crop_box(img.shape, 240, 400)      # the course's (w - 400) x 400 style
    >>> crop.x, crop.y, crop.width, crop.height
    (200, 40, 240, 400)
    >>> crop.to_full(10, 5)
    (210.0, 45.0)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from floorsight.errors import InvalidParameterError, brief
from floorsight.vision.validate import require_image


@dataclass(frozen=True)
class CropBox:
    """A rectangle inside an image: top-left corner ``(x, y)`` and size, in pixels."""

    x: int
    y: int
    width: int
    height: int

    def apply(self, image: np.ndarray) -> np.ndarray:
        """The part of ``image`` inside the box (a view, not a copy)."""
        return image[self.y : self.y + self.height, self.x : self.x + self.width]

    def to_full(self, x: float, y: float) -> tuple[float, float]:
        """Map a point in crop pixels to full-image pixels."""
        return float(x + self.x), float(y + self.y)


def _check_inside(shape: tuple[int, ...], box: CropBox, what: str) -> CropBox:
    h, w = shape[:2]
    if box.width < 1 or box.height < 1:
        raise InvalidParameterError(f"{what}: {box.width}x{box.height} is empty")
    if box.x < 0 or box.y < 0 or box.x + box.width > w or box.y + box.height > h:
        raise InvalidParameterError(
            f"{what}: {box.width}x{box.height} at ({box.x}, {box.y}) does not fit in the "
            f"{w}x{h} image"
        )
    return box


def centre_crop_box(shape: tuple[int, ...], width: int, height: int) -> CropBox:
    """A ``width`` x ``height`` box centred in an image of ``shape`` (H, W[, C]); when the
    spare space is odd the box sits one pixel nearer the top-left.

    Args:
        shape: the image's shape.
        width: box width, in pixels.
        height: box height, in pixels.

    Returns:
        The box (x, y of its top-left corner, width, height), in pixels.

    Raises:
        InvalidParameterError: when the crop is smaller than 1 x 1 or larger than the image.
    """
    h, w = shape[:2]
    if width > w or height > h or width < 1 or height < 1:
        raise InvalidParameterError(
            f"crop {width}x{height}: must be at least 1x1 and fit in the {w}x{h} image"
        )
    return CropBox((w - width) // 2, (h - height) // 2, width, height)


def centre_crop(image: np.ndarray, width: int, height: int) -> tuple[np.ndarray, CropBox]:
    """Crop the centre of ``image``; returns the crop and its box.

    Args:
        image: image (H x W or H x W x C).
        width: crop width, in pixels.
        height: crop height, in pixels.

    Returns:
        ``(crop, box)``: the crop (a view of ``image``, not a copy) and its box in the
        full image.

    Raises:
        InvalidImageError: ``image`` is not an image.
        InvalidParameterError: the crop is smaller than 1 x 1 or larger than the image.

    Example:
        >>> part, box = centre_crop(np.zeros((10, 10), np.uint8), 4, 2)
        >>> part.shape, (box.x, box.y)
        ((2, 4), (3, 4))
    """
    require_image(image)
    box = centre_crop_box(image.shape, width, height)
    return box.apply(image), box


def bottom_band(image: np.ndarray, height: int | float) -> tuple[np.ndarray, CropBox]:
    """The full-width band at the bottom of ``image``, as line followers look at.

    Args:
        height: rows in pixels (int) or a fraction of the image height (float in (0, 1]).

    Example:
        >>> band, box = bottom_band(np.zeros((100, 50), np.uint8), 0.2)
        >>> band.shape, box.y
        ((20, 50), 80)
    """
    require_image(image)
    h, w = image.shape[:2]
    rows = _rows(height, h, "bottom band")
    box = _check_inside(image.shape, CropBox(0, h - rows, w, rows), "bottom band")
    return box.apply(image), box


def _rows(height: int | float, image_height: int, what: str) -> int:
    if isinstance(height, float):
        if not 0.0 < height <= 1.0:
            raise InvalidParameterError(f"{what}: fraction {height} must lie in (0, 1]")
        return max(1, round(height * image_height))
    if height < 1 or height > image_height:
        raise InvalidParameterError(
            f"{what}: {height} rows must lie in 1-{image_height} for this image"
        )
    return int(height)


def roi(image: np.ndarray, x: int, y: int, width: int, height: int) -> tuple[np.ndarray, CropBox]:
    """A region of interest; raises when it does not lie inside the image.

    Args:
        image: image (H x W or H x W x C).
        x: column of the region's left edge, in pixels.
        y: row of the region's top edge, in pixels.
        width: region width, in pixels.
        height: region height, in pixels.

    Returns:
        ``(region, box)``: the region (a view of ``image``, not a copy) and its box.

    Raises:
        InvalidImageError: ``image`` is not an image.
        InvalidParameterError: the region is empty or does not fit in the image.

    Example:
        >>> part, _ = roi(np.zeros((10, 10), np.uint8), 2, 3, 4, 5)
        >>> part.shape
        (5, 4)
    """
    require_image(image)
    box = _check_inside(image.shape, CropBox(x, y, width, height), "region of interest")
    return box.apply(image), box


#: Largest side ``parse_size`` accepts (a camera or a crop): 16384 pixels.
MAX_SIDE = 16384


def parse_size(text: str) -> tuple[int, int]:
    """Parse ``"WxH"`` into ``(width, height)``.

    Example:
        >>> parse_size("240x400")
        (240, 400)
    """
    parts = text.lower().split("x")
    try:
        width, height = (int(p) for p in parts)
    except ValueError as err:
        raise InvalidParameterError(
            f"size {brief(text)}: expected WIDTHxHEIGHT in whole pixels, e.g. 240x400"
        ) from err
    if not (1 <= width <= MAX_SIDE and 1 <= height <= MAX_SIDE):
        raise InvalidParameterError(
            f"size {width}x{height}: each side must be from 1 to {MAX_SIDE} pixels")
    return width, height
