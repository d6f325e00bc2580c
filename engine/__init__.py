"""Exact suspension kinematics (numpy; no Excel, no files but design JSON).

    import engine
    design = engine.load_design("design.json")     # or a dict; CEVT or ISO frame
    res = engine.vertical(design)                   # parallel wheel travel
    res = engine.steering(design, mode="ground")    # rack travel, contact centre at ground
    res = engine.roll(design)                       # opposite wheel travel, both wheels
    res = engine.bump_steer_map(design)             # wheel travel x rack positions
    res.to_dict()                                   # the JSON of `suskin solve --json`
    engine.vertical_near(design, res, [12.5])       # more travels, solved from res's poses
    engine.sensitivity(design)                      # d(characteristic, gain)/d(hardpoint coordinate)
    engine.solve_targets(design, targets, free)     # move free coordinates to meet targets

ISO 8855 axes inside (X forward, Y left, Z up), mm and degrees; results give points in the
design's own frame. Where things are: design.py (hardpoints, derived hp20/hp21),
mechanisms/ (one module per suspension type - macpherson.py, double_wishbone.py: its
hardpoints, link equations and Jacobian; base.py the rigid knuckle, driver and wishbone
arms they share), continuation.py (the
solver, for any type), characteristics.py
(camber, toe, KPI, caster, scrub, trail, roll centre, anti-dive, Ackermann ...),
sweeps.py (vertical, steering, batch), roll.py (the axle in roll), bump_steer.py (the
bump-steer map), steering_package.py (turning circle, Ackermann, steering ratio),
results.py (keys, units, JSON), records.py (the record classes' shared repr/eq/hash),
sensitivity.py (exact derivatives, tolerance stack), targets.py (inverse design; scipy
imported there only).
"""
from .design import Design, load_design
from .errors import DesignError
from .bump_steer import MapResult, bump_steer_map
from .results import (CHARACTERISTICS, GAIN_UNITS, MAP_KEYS, ROLL_GAIN_UNITS, ROLL_GAINS, ROLL_KEYS,
                      STEERING_KEYS, STEERING_SUMMARY, VERTICAL_KEYS, Characteristic, SweepResult,
                      vertical_keys)
from .roll import RollResult, roll
from .sensitivity import SensitivityResult, ToleranceStack, sensitivity
from .settings import Settings
from .sweeps import STEER_MODES, batch_vertical, steering, sweep, vertical, vertical_near
from .targets import TargetResult, solve_targets

__all__ = ["CHARACTERISTICS", "Characteristic", "Design", "DesignError", "GAIN_UNITS", "MAP_KEYS", "MapResult",
           "ROLL_GAIN_UNITS", "ROLL_GAINS", "ROLL_KEYS", "RollResult", "STEERING_KEYS",
           "STEERING_SUMMARY", "STEER_MODES", "SensitivityResult", "Settings", "SweepResult", "TargetResult",
           "ToleranceStack", "VERTICAL_KEYS", "batch_vertical", "bump_steer_map", "load_design", "roll",
           "sensitivity", "solve_targets", "steering", "sweep", "vertical", "vertical_keys", "vertical_near"]
