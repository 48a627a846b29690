"""Odometry drift with the default error model: one corridor leg stays localizable, a whole
tour without correction does not."""

from __future__ import annotations

import math

import numpy as np
import pytest
from simhelpers import drive, ias_sim, path_length, tour_path

from core.geometry import Pose
from sim.odometry import Odometry, body_motion
from sim.scenario import OdometryParams

LEG = [(21.6, 9.6), (16.6, 9.6)]  # 5 m west along the corridor from the start


def _error(sim, frames) -> float:
    truth, odo = sim.truth().pose, frames[-1].odometry
    return math.hypot(truth.x - odo.x, truth.y - odo.y)


def _leg_errors(seeds, scenario="") -> np.ndarray:
    out = []
    for seed in seeds:
        sim = ias_sim(scenario, seed=seed)
        out.append(_error(sim, drive(sim, LEG)))
    return np.array(out)


def test_one_corridor_leg_of_5_m_stays_within_0_2_m():
    errors = _leg_errors(range(12))
    assert errors.max() < 0.2
    assert errors.min() > 0.02  # the error model is really on


def test_a_whole_tour_without_correction_ends_more_than_0_5_m_off():
    path = tour_path()
    assert path_length(path) > 90.0
    for seed in (0, 1):
        sim = ias_sim(seed=seed)
        frames = drive(sim, path)
        assert sim.truth().pose.distance_to(Pose(*path[-1], 0.0)) < 0.15  # the tour was driven
        assert sim.truth().contacts == 0
        assert _error(sim, frames) > 0.5


def test_leg_drift_statistics_over_seeds_match_the_error_model():
    seeds = range(30)
    systematic = _leg_errors([0], "[odometry]\nnoise = 0.0\n")[0]
    errors = _leg_errors(seeds)
    # scale 1 % of 5 m along, 0.5 deg/m heading drift: 0.0087 * 5^2 / 2 = 0.11 m across
    assert systematic == pytest.approx(math.hypot(0.05, 0.109), abs=0.02)
    assert errors.mean() == pytest.approx(systematic, abs=0.01)
    assert 0.001 < errors.std() < 0.03
    assert len(set(errors.round(9))) == len(errors)  # every seed drifts differently


def test_without_error_the_odometry_follows_the_truth():
    sim = ias_sim("[odometry]\nscale_error = 0.0\nheading_drift_deg_per_m = 0.0\nnoise = 0.0\n")
    frames = drive(sim, LEG)
    assert _error(sim, frames) < 1e-9
    assert frames[-1].odometry.theta == pytest.approx(sim.truth().pose.theta, abs=1e-9)


def test_odometry_integrates_scale_and_drift():
    odo = Odometry(Pose(0.0, 0.0, 0.0), OdometryParams(0.02, math.radians(1.0), 0.0),
                   np.random.default_rng(0))
    for _ in range(100):
        odo.update(0.01, 0.0)
    assert odo.pose.theta == pytest.approx(math.radians(1.0), rel=1e-9)  # 1 m driven
    assert math.hypot(odo.pose.x, odo.pose.y) == pytest.approx(1.02, rel=1e-4)


def test_body_motion_splits_forward_distance_and_turn():
    ds, dth = body_motion(Pose(1.0, 1.0, math.pi / 2), Pose(1.0, 1.3, math.pi / 2 + 0.1))
    assert ds == pytest.approx(0.3 * math.cos(0.05)) and dth == pytest.approx(0.1)
