"""Shared fixtures: small synthetic images with known answers."""

from __future__ import annotations

import cv2
import numpy as np
import pytest


@pytest.fixture
def red_disc_image() -> tuple[np.ndarray, tuple[int, int], int]:
    """A red disc on grey whose left half has hue ~175 and right half hue ~3 (wraps 0)."""
    img = np.full((120, 160, 3), 128, np.uint8)
    centre, radius = (80, 60), 30
    left = np.zeros(img.shape[:2], np.uint8)
    cv2.circle(left, centre, radius, 255, -1)
    right = left.copy()
    left[:, centre[0]:] = 0
    right[:, : centre[0]] = 0
    img[left > 0] = (40, 0, 230)   # hue 175
    img[right > 0] = (0, 25, 230)  # hue 3
    return img, centre, radius
