"""A front-view planar MacPherson design and its closed-form kinematics (test helper).

Every knuckle point lies in x = 0 except the tie rod, which runs parallel to the lower
arm, so the motion stays planar (no bump steer): the left wheel (ISO y > 0) in (y, z).
"""
import math

import numpy as np
from scipy.optimize import brentq

import engine

A_Y, A_Z = 350.0, 200.0                     # lower-arm pivot axis, parallel to X
B0 = np.array([720.0, 180.0])               # ball joint (y, z)
T = np.array([560.0, 850.0])                # top mount (y, z)
WC0 = np.array([780.0, 330.0])              # wheel centre (y, z)
RADIUS = 300.0


def planar_design(**settings):
    """The planar design (ISO frame, left wheel), settings overridden by ``settings``."""
    return engine.load_design(planar_raw(**settings))


def planar_raw(**settings):
    """The planar design's JSON dict (see planar_design)."""
    hp6 = [0.0, *B0]
    hp44 = list(np.array(hp6) + 0.4 * (np.array([0.0, *T]) - np.array(hp6)))
    return {
        "frame": "iso",
        "hardpoints": {"hp3": [200.0, A_Y, A_Z], "hp4": [-200.0, A_Y, A_Z], "hp6": hp6,
                       "hp7": [0.0, *T], "hp44": hp44, "hp9": [0.0, *WC0],
                       "hp12": [-150.0, *B0], "hp14": [-150.0, A_Y, A_Z]},
        "settings": {"bump_mm": 80, "rebound_mm": -80, "steps": 16, "rack_travel_mm": 0,
                     "tyre_loaded_radius_mm": RADIUS, "wheelbase_mm": 2700,
                     "static_camber_deg": 0.0, "static_toe_deg": 0.0, **settings}}


def closed_form(dz):
    """Knuckle rotation (rad, about +X), ball joint and wheel centre for wheel travel dz."""
    r = math.hypot(B0[0] - A_Y, B0[1] - A_Z)
    th0 = math.atan2(B0[1] - A_Z, B0[0] - A_Y)

    def state(th):
        b = np.array([A_Y + r * math.cos(th), A_Z + r * math.sin(th)])
        phi = math.atan2(*(T - b)[::-1]) - math.atan2(*(T - B0)[::-1])
        c, s = math.cos(phi), math.sin(phi)
        wc = b + np.array([[c, -s], [s, c]]) @ (WC0 - B0)
        return phi, b, wc

    th = brentq(lambda x: state(x)[2][1] - WC0[1] - dz, th0 - 0.6, th0 + 0.6)
    return state(th)


def line_intersection(p1, d1, p2, d2):
    """Intersection of the lines p1 + a d1 and p2 + b d2 (2-D)."""
    m = np.array([d1, -d2]).T
    a, _ = np.linalg.solve(m, p2 - p1)
    return p1 + a * d1


def instant_centre(b):
    """Front-view instant centre of the knuckle with ball joint at b: the lower arm line
    meets the normal to the strut at the top mount."""
    return line_intersection(np.array([A_Y, A_Z]), b - np.array([A_Y, A_Z]), T,
                             np.array([-(T - b)[1], (T - b)[0]]))


def contact_centre(wc, tilt):
    """Lowest point (y, z) of the wheel disc of the knuckle turned by ``tilt`` (rad, +X)."""
    return wc + RADIUS * np.array([math.sin(tilt) * math.cos(tilt), -math.cos(tilt) ** 2]) \
        / abs(math.cos(tilt))
