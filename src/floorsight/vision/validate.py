"""Input checks shared by the vision functions, with messages that say what is allowed.

Example:
    >>> import numpy as np
    >>> require_bgr(np.zeros((4, 4, 3), np.uint8)).shape
    (4, 4, 3)
"""

from __future__ import annotations

import numpy as np

from floorsight.errors import InvalidImageError

MIN_SIDE = 2


def require_image(image: np.ndarray, what: str = "image") -> np.ndarray:
    """Check that ``image`` is a 2-D (grey) or 3-D (colour) array of at least 2x2 pixels.

    Raises:
        InvalidImageError: on a non-array, an empty or 1-pixel-wide image, or more than 3 axes.
    """
    if not isinstance(image, np.ndarray):
        raise InvalidImageError(f"{what}: expected a numpy array, got {type(image).__name__}")
    if image.ndim not in (2, 3):
        raise InvalidImageError(
            f"{what}: expected an H x W or H x W x C array, got shape {image.shape}"
        )
    h, w = image.shape[:2]
    if h < MIN_SIDE or w < MIN_SIDE:
        raise InvalidImageError(
            f"{what}: {w}x{h} pixels is too small, at least {MIN_SIDE}x{MIN_SIDE} is needed"
        )
    return image


def require_bgr(image: np.ndarray, what: str = "image") -> np.ndarray:
    """Check that ``image`` is a BGR uint8 colour image (H x W x 3).

    Raises:
        InvalidImageError: on any other shape, channel count or dtype.
    """
    require_image(image, what)
    if image.ndim != 3 or image.shape[2] != 3:
        channels = 1 if image.ndim == 2 else image.shape[2]
        raise InvalidImageError(
            f"{what}: expected a 3-channel BGR colour image, got {channels} channel(s)"
        )
    if image.dtype != np.uint8:
        raise InvalidImageError(f"{what}: expected uint8 pixels, got {image.dtype}")
    return image


def require_mask(mask: np.ndarray, what: str = "mask") -> np.ndarray:
    """Check that ``mask`` is a single-channel uint8 or bool image.

    Raises:
        InvalidImageError: on more than one channel or another dtype.
    """
    require_image(mask, what)
    if mask.ndim != 2:
        raise InvalidImageError(
            f"{what}: expected a single-channel mask, got {mask.shape[2]} channels"
        )
    if mask.dtype not in (np.uint8, np.bool_):
        raise InvalidImageError(f"{what}: expected uint8 or bool pixels, got {mask.dtype}")
    return mask


def as_mask_u8(mask: np.ndarray) -> np.ndarray:
    """Return ``mask`` as uint8 with 0 and 255 (a bool mask is converted)."""
    require_mask(mask)
    if mask.dtype == np.bool_:
        return mask.astype(np.uint8) * 255
    return mask
