"""Characteristic definitions on closed-form inputs (signs and formulas of DESIGN.md)."""
import math

import numpy as np
import pytest

import engine
from engine.characteristics import arm_angle, kingpin, wheel_angles
from engine.steering_package import ackermann_pct


def test_ackermann_percent_ideal_parallel_and_undefined():
    track, wheelbase = 1560.0, 2730.0
    outer = 20.0
    ideal_inner = math.degrees(math.atan(1.0 / (1.0 / math.tan(math.radians(outer)) - track / wheelbase)))
    k = ackermann_pct(np.array([ideal_inner, outer, 0.0]), np.array([outer, outer, 0.0]), track, wheelbase)
    assert k[0] == pytest.approx(100.0)
    assert k[1] == pytest.approx(0.0)
    assert np.isnan(k[2])  # straight ahead: undefined


def test_wheel_angle_signs_for_both_sides():
    c, t = math.radians(2.0), math.radians(0.5)
    for side in (1, -1):
        # outboard spin axis tipped down (top of the wheel out) and its front turned in
        axis = np.array([[math.sin(t) * math.cos(c), side * math.cos(t) * math.cos(c), -math.sin(c)]])
        camber, toe = wheel_angles(side, axis)
        assert camber[0] == pytest.approx(2.0) and toe[0] == pytest.approx(0.5)


def test_kingpin_signs_left_wheel():
    # left wheel (ISO y > 0): top mount inboard and rearward of the ball joint
    hp6 = np.array([[0.0, 700.0, 150.0]])
    hp7 = np.array([[-50.0, 600.0, 850.0]])
    ground = np.array([[10.0, 720.0, 0.0]])
    kpi, caster, scrub, trail = kingpin(1, hp6, hp7, ground)
    assert kpi[0] == pytest.approx(math.degrees(math.atan2(100, 700)))
    assert caster[0] == pytest.approx(math.degrees(math.atan2(50, 700)))
    foot_y = 700 + 100 * 150 / 700   # the axis extended down to z = 0 goes outboard
    foot_x = 50 * 150 / 700
    assert scrub[0] == pytest.approx(720 - foot_y)
    assert trail[0] == pytest.approx(foot_x - 10.0)


def test_arm_angle_right_angle():
    hp6, hp7 = np.array([[0.0, 0, 0]]), np.array([[0.0, 0, 100]])
    hp12 = np.array([[-100.0, 0, 50]])      # steering arm straight back from the axis
    hp14 = np.array([[-100.0, -300, 50]])   # track rod across the car
    assert arm_angle(hp6, hp7, hp12, hp14)[0] == pytest.approx(90.0)


def test_anti_percent_needs_cog_and_split(standin_raw):
    g = engine.vertical(engine.load_design(standin_raw)).gains
    assert g["anti_dive_pct"] is None and g["anti_lift_pct"] is None
    standin_raw["settings"].update(cog_height_mm=550.0, brake_front_fraction=0.7, drive_front_fraction=1.0)
    g2 = engine.vertical(engine.load_design(standin_raw)).gains
    # % anti-dive = tan(theta) * front brake share * wheelbase / CoG height (Milliken)
    assert g2["anti_dive_pct"] == pytest.approx(g["anti_dive_tan"] * 0.7 * 2730 / 550 * 100)
    assert g2["anti_lift_pct"] == pytest.approx(g["anti_lift_tan"] * 1.0 * 2730 / 550 * 100)
    assert g2["anti_dive_tan"] == pytest.approx(g["anti_dive_tan"])
