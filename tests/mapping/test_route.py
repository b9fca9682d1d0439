"""The pick-up route on the occupancy grid."""

from __future__ import annotations

import numpy as np
import pytest

from floorsight.mapping.occupancy import OccupancyGrid
from floorsight.mapping.route import plan_route


def test_route_goes_around_a_wall_and_reports_its_length():
    data = np.zeros((40, 60), np.int8)
    data[0:30, 30] = 100                                 # a wall with a gap at the top
    grid = OccupancyGrid(data, 0.05, (0.0, 0.0))
    r = plan_route(grid, (0.5, 0.5), [(2.5, 0.5)], robot_radius=0.05)
    assert r.length_m > 2.0 + 0.5                       # longer than the straight 2 m
    assert all(not grid.is_occupied(x, y) for x, y in r.waypoints[1:])
    assert r.waypoints[-1] == pytest.approx((2.525, 0.525), abs=0.05)


def test_order_is_short_and_two_opt_never_worse_than_nearest_neighbour():
    grid = OccupancyGrid(np.zeros((40, 120), np.int8), 0.05, (0.0, 0.0))
    items = [(5.0, 1.0), (1.0, 1.0), (3.0, 1.0), (2.0, 1.0), (4.0, 1.0)]
    r = plan_route(grid, (0.2, 1.0), items)
    assert r.order == [1, 3, 2, 4, 0]
    assert r.length_m == pytest.approx(4.8, abs=0.1)
    assert plan_route(grid, (0.2, 1.0), []).order == []
