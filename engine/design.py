"""Design model: hardpoints plus settings, in ISO 8855, for one wheel (front or rear axle).

A design comes from the design JSON of DESIGN.md or a plain dict. Hardpoints may be
given in the CEVT design frame (X rearward, Y right, Z up) or in ISO 8855 (X forward,
Y left, Z up), mm, any origin; y = 0 is the vehicle centre plane. The side (left or
right wheel) is found from the sign of the wheel centre's y; the engine handles both.

The suspension type (design JSON "suspension", default "macpherson") names the
mechanism module (engine.mechanisms) whose hardpoint codes (or their descriptive role
names, e.g. "upper_ball"), bodies, options (double wishbone: "damper_on", "spring_on")
and geometry checks apply. For every type: "steered" (default true; false: the tie rod
is a toe link whose inner point is fixed to the body, and there is no rack travel) and
"axle" ("front" | "rear"; default "front", "rear" for an unsteered design).
Derived points (thesis appendix C, done exactly for either side), for every type:
* hp20 spindle-axis point: 100 mm inboard of hp9 along the spin axis set by the static
  camber (+ top outward) and static toe (+ toe-in).
* hp21 tyre contact point: hp9 + loaded radius along the wheel plane's lowest direction.
and the type's own (MacPherson: hp46, 10 % of the way from hp44 towards hp7).
"""
from dataclasses import asdict, field
from pathlib import Path

import numpy as np

from .errors import DesignError, quoted
from .frames import FRAMES, from_iso, to_iso
from .inputs import MAX_COORDINATE_MM, check_design, read_json_file, within
from .mechanisms import DEFAULT as DEFAULT_SUSPENSION
from .mechanisms import MECHANISMS
from .records import record
from .rotation import norm
from .settings import Settings, settings_from_dict

SPINDLE_OFFSET_MM = 100.0
AXLES = ("front", "rear")
_MIN_LENGTH_MM = 0.1


@record
class Design:
    """One wheel's suspension design, solved in ISO 8855 (mm, deg).

    points_iso: code -> (3,) ISO coordinates, including the derived points.
    bodies: code -> a body of the suspension type ("knuckle", "chassis", "rack", ...) or
    None (unknown: carried through unchanged). side: +1 for the left wheel (y > 0 in
    ISO), -1 for the right. suspension: the type's name (engine.mechanisms). axle:
    "front" | "rear". steered: False when hp14 is fixed to the body (a toe link).
    options: the type's own options, resolved (double wishbone: damper_on, spring_on).
    """
    frame: str
    points_iso: dict
    settings: Settings
    bodies: dict
    side: int
    suspension: str = DEFAULT_SUSPENSION
    axle: str = "front"
    steered: bool = True
    options: dict = field(default_factory=dict)

    @property
    def mechanism(self):
        """The suspension type's mechanism module (engine.mechanisms)."""
        return MECHANISMS[self.suspension]

    @property
    def fixed_bodies(self):
        """code -> body of the points whose body the mechanism fixes for this design."""
        return fixed_bodies(self.mechanism, self.options, self.steered)

    @property
    def side_name(self):
        return "left" if self.side > 0 else "right"

    @property
    def input_points(self):
        """code -> (x, y, z) in the input frame, including derived points."""
        return {c: tuple(float(v) for v in from_iso(p, self.frame)) for c, p in self.points_iso.items()}

    def to_dict(self):
        """The design JSON (input frame) that load_design reads back to this design:
        the given hardpoints (not the derived ones), every setting, the extra bodies, the
        axle, steering and the type's options."""
        mech = self.mechanism
        fixed = self.fixed_bodies
        return {"frame": self.frame, "suspension": self.suspension, "axle": self.axle,
                "steered": self.steered, **self.options,
                "hardpoints": {c: list(p) for c, p in self.input_points.items()
                               if c not in mech.DERIVED_CODES},
                "settings": asdict(self.settings),
                "bodies": {c: b for c, b in self.bodies.items() if b is not None and c not in fixed}}

    def to_input_frame(self, xyz_iso):
        """ISO point(s) (..., 3) -> the frame the design was given in."""
        return from_iso(xyz_iso, self.frame)

    def mirrored(self):
        """The same suspension on the other side of the car (mirror in y = 0)."""
        flip = np.array([1.0, -1.0, 1.0])
        return Design(self.frame, {c: p * flip for c, p in self.points_iso.items()},
                      self.settings, dict(self.bodies), -self.side, self.suspension, self.axle,
                      self.steered, dict(self.options))


def spin_axis_outboard(camber_deg, toe_deg, side):
    """Unit spin axis pointing outboard, ISO axes, from camber (+ top out) and toe (+ in)."""
    c, t = camber_deg * (np.pi / 180.0), toe_deg * (np.pi / 180.0)  # complex-step safe
    return np.array([np.sin(t) * np.cos(c), side * np.cos(t) * np.cos(c), -np.sin(c)])


def lowest_direction(axis):
    """Unit vector(s) in the wheel plane (normal `axis`, (..., 3)) pointing most downward."""
    down = np.array([0.0, 0.0, -1.0])
    q = down - (axis @ down)[..., None] * axis
    return q / norm(q, keepdims=True)


def _point(code, value):
    """The point [x, y, z] (engine.inputs.check_design checked its shape): each coordinate
    by the Numbers rule, within +-MAX_COORDINATE_MM."""
    return np.array([within(v, f"hardpoint {code}: {axis} =", MAX_COORDINATE_MM, "mm", " (10 m from the origin)")
                     for axis, v in zip("xyz", value)])


def derive_points(p, s, side, mech):
    """Add the derived points to p (code -> ISO point, in place), as load_design does:
    hp20 and hp21 from hp9 and settings s (static camber/toe, loaded radius), then the
    mechanism module mech's own (MacPherson hp46). Complex-step safe; stacked designs
    alike (points (P, 3), static camber and toe (P,))."""
    a = np.moveaxis(spin_axis_outboard(s.static_camber_deg, s.static_toe_deg, side), 0, -1)
    p["hp20"] = p["hp9"] - SPINDLE_OFFSET_MM * a
    p["hp21"] = p["hp9"] + s.tyre_loaded_radius_mm * lowest_direction(a)
    mech.derive(p)


def read_json(source, what):
    """The parsed JSON of a path (str or Path), or ``source`` itself (a dict, ...);
    DesignError "<what> file ... <what is wrong>" (engine.inputs.read_json_file)."""
    if not isinstance(source, (str, Path)):
        return source
    return read_json_file(source, what)


def load_design(source):
    """Build a Design from a design-JSON path, a JSON string's parsed dict, or a dict.

    dict form: {"frame": "cevt"|"iso", "suspension": "macpherson" (default) |
    "double_wishbone", "hardpoints": {code or role name: [x, y, z]}, "settings": {...},
    "bodies": {code: body} (optional, for extra points), "steered": true|false,
    "axle": "front"|"rear", and the type's options (e.g. "damper_on")}.
    Raises DesignError naming the hardpoint or setting at fault.
    """
    raw = read_json(source, "design")
    suspension = raw.get("suspension", DEFAULT_SUSPENSION) if isinstance(raw, dict) else None
    mech = MECHANISMS.get(suspension) if isinstance(suspension, str) else None
    check_design(raw, mech.DERIVED_CODES if mech else (), mech.ALIASES if mech else {})
    frame = raw.get("frame", "iso").lower()
    if frame not in FRAMES:
        raise DesignError(f"frame {quoted(raw.get('frame'))} is not one of {', '.join(FRAMES)}")
    hps = raw.get("hardpoints")
    if not hps:
        raise DesignError("the design has no 'hardpoints' table")
    if mech is None:
        raise DesignError(f"suspension {quoted(suspension)} is not one of {', '.join(MECHANISMS)}")
    settings = settings_from_dict(raw.get("settings") or {})
    hps = _codes(hps, mech)
    for code in mech.REQUIRED_CODES:
        if code not in hps or hps[code] is None:
            raise DesignError(f"hardpoint {code} ({mech.HARDPOINT_NAMES[code]}) is missing")
    steered, axle, opts = _options(raw, mech)
    p = {str(c): to_iso(_point(c, v), frame) for c, v in hps.items()
         if c not in mech.DERIVED_CODES and v is not None}
    wc_y = p["hp9"][1]
    if abs(wc_y) < _MIN_LENGTH_MM:
        raise DesignError("hardpoint hp9 (wheel centre) has y = 0: cannot tell the left wheel from the right")
    side = 1 if wc_y > 0 else -1
    mech.check_geometry(p)
    derive_points(p, settings, side, mech)
    fixed = fixed_bodies(mech, opts, steered)
    bodies = dict(fixed)
    for code, body in (raw.get("bodies") or {}).items():
        if body not in mech.BODIES:
            raise DesignError(f"hardpoint {code}: body {quoted(body)} is not one of {', '.join(mech.BODIES)}")
        if code in fixed:
            raise DesignError(f"hardpoint {code}: its body is fixed by the mechanism ({fixed[code]})")
        bodies[code] = body
    for code in p:
        bodies.setdefault(code, None)
    return Design(frame, p, settings, bodies, side, suspension, axle, steered, opts)


def fixed_bodies(mech, options, steered):
    """code -> body fixed by mechanism module ``mech`` for a design with these options;
    an unsteered design's rack point is on the chassis (a toe link's inner point)."""
    fixed = mech.default_bodies(options)
    if not steered:
        fixed[mech.RACK_CODE] = "chassis"
    return fixed


def _codes(hps, mech):
    """The hardpoints table with the type's descriptive role names replaced by codes."""
    out = {}
    for key, value in hps.items():
        code = mech.ALIASES.get(key, key)
        if code in out:
            raise DesignError(f"hardpoint {code} is given twice (as {code} and as {key})")
        out[code] = value
    return out


def _options(raw, mech):
    """(steered, axle, the type's options) from the design JSON, validated."""
    for other in MECHANISMS.values():
        for name in other.OPTION_NAMES:
            if name in raw and name not in mech.OPTION_NAMES:
                raise DesignError(f"{name} applies to suspension {other.NAME!r}, not {mech.NAME!r}")
    steered = raw.get("steered", True)
    if not isinstance(steered, bool):
        raise DesignError(f"steered: {quoted(steered)} is not true or false")
    axle = raw.get("axle", "front" if steered else "rear")
    if not isinstance(axle, str) or axle not in AXLES:
        raise DesignError(f"axle: {quoted(axle)} is not one of {', '.join(AXLES)}")
    return steered, axle, mech.options(raw)
