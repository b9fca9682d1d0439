"""Evaluation against ground truth, with known answers."""

from __future__ import annotations

import numpy as np
import pytest

from floorsight.eval.detection import evaluate, grid_scores


def test_matching_within_ten_centimetres():
    truth = np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]])
    det = np.array([[0.02, 0.0], [1.0, 0.08], [2.5, 0.0]])
    m = evaluate(det, truth)
    assert (m.true_positives, m.false_positives, m.false_negatives) == (2, 1, 1)
    assert m.recall == pytest.approx(2 / 3) and m.precision == pytest.approx(2 / 3)
    assert m.mean_error_m == pytest.approx(0.05) and m.max_error_m == pytest.approx(0.08)
    assert m.duplicates == 0


def test_one_item_reported_twice_is_a_duplicate():
    m = evaluate([[0.0, 0.0], [0.05, 0.0]], [[0.02, 0.0]])
    assert m.true_positives == 1 and m.duplicates == 1 and m.precision == 0.5


def test_empty_cases():
    m = evaluate(np.zeros((0, 2)), [[0, 0]])
    assert m.recall == 0.0 and m.precision == 1.0 and m.mean_error_m is None
    assert evaluate([[0, 0]], np.zeros((0, 2))).precision == 0.0


def test_ipa_grid_tolerance_is_two_cells():
    assert grid_scores(np.array([[0.0, 0.0]]), np.array([[0.12, 0.0]])) == (1.0, 1.0)
    assert grid_scores(np.array([[0.0, 0.0]]), np.array([[0.16, 0.0]])) == (0.0, 0.0)
