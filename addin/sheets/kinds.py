"""What the sheets show, as data: every quantity's label, unit, sign and number format,
and every run kind's x quantity, axis range, graphs and design-value table.

A new run kind (roll, a bump-steer map, ...) is one :class:`RunKind` entry in
:data:`RUN_KINDS` - its x key, how its x range follows from the settings, its graphs and
its summary columns - plus the labels of any new quantity in :data:`QUANTITIES`. The run
sheet, the figure sheet, their charts and tables are built from these entries alone
(``addin.sheets.runsheet``, ``addin.sheets.figures``, ``addin.sheets.charts``).

Frames: every number on a sheet is in the sheet's frame (the frame of the hardpoints on
Input, ``cevt`` or ``iso``). The engine gives characteristics in ISO 8855 signs; a
quantity that is a component along X or Y (:attr:`Quantity.axis`) changes sign between
the two frames (the CEVT design frame is the ISO frame turned 180 deg about Z), so the
sheets show it in their own frame and say so (:meth:`Quantity.plus_in`). Angles defined
by the wheel or the kingpin (camber + top outward, ...) do not depend on the frame.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import field

import engine
from engine.frames import FRAMES

from addin.sheets.steps import CHANGES, at_rack, map_steps, rack_of, roll_steps, steering_steps
from engine.records import record

FRAME_NAMES = {"cevt": "CEVT design axes: X rearward, Y right, Z up",
               "iso": "ISO 8855: X forward, Y left, Z up"}
#: Number format of a quantity by its unit (Excel number format codes).
UNIT_FORMATS = {"deg": "0.00", "mm": "0.0", "-": "0.000", "%": "0.0", "s": "0.0", "1/m": "0.000"}
RESIDUAL_FORMAT = "0.0E+00"


@record(frozen=True)
class Quantity:
    """How a sheet shows one quantity.

    ``plus``: what a positive value means, one text, or one per frame for a component
    along X or Y; ``short``: the same in a few words for axis titles; ``axis``: "x" or
    "y" when the value is a component along that axis of the sheet's frame (its sign
    follows the frame), else None.
    """

    key: str
    label: str
    unit: str
    plus: str | Mapping[str, str] = ""
    short: str | Mapping[str, str] = ""
    axis: str | None = None
    number_format: str | None = None

    @property
    def heading(self) -> str:
        """"Camber [deg]"."""
        return f"{self.label} [{self.unit}]"

    @property
    def fmt(self) -> str:
        return self.number_format or UNIT_FORMATS.get(self.unit, "0.000")

    def plus_in(self, frame: str) -> str:
        return self.plus.get(frame, "") if isinstance(self.plus, Mapping) else self.plus

    def short_in(self, frame: str) -> str:
        return self.short.get(frame, "") if isinstance(self.short, Mapping) else self.short

    def sign_in(self, frame: str, source: str = "iso") -> float:
        """-1.0 when a value of this quantity changes sign from the frame ``source``
        (default: the engine's ISO) to ``frame`` (an X or Y component between cevt and
        iso), else 1.0: the factor of its values, and of its derivatives."""
        return -1.0 if self.axis in ("x", "y") and frame != source else 1.0

    def in_frame(self, value: float | None, frame: str, source: str = "iso") -> float | None:
        """A value of this quantity given in the frame ``source`` (default: the engine's
        ISO), in ``frame``: X and Y components turn sign between cevt and iso."""
        if not isinstance(value, (int, float)) or self.axis not in ("x", "y") or frame == source:
            return value
        return 0.0 - value     # not -value: no "-0.0" at design


def _q(key: str, plus="", short="", axis=None, label=None, unit=None, fmt=None) -> Quantity:
    c = engine.CHARACTERISTICS.get(key) or engine.STEERING_SUMMARY.get(key) or engine.ROLL_GAINS.get(key)
    return Quantity(key, label or c.label, unit or c.unit, plus, short, axis, fmt)


_PER_FRAME_X = {"iso": "forward (+X, ISO)", "cevt": "rearward (+X, CEVT)"}
_PER_FRAME_X_SHORT = {"iso": "forward", "cevt": "rearward"}
_PER_FRAME_Y = {"iso": "to +Y (vehicle left)", "cevt": "to +Y (vehicle right)"}
_PER_FRAME_Y_SHORT = {"iso": "to +Y, left", "cevt": "to +Y, right"}

#: Every quantity a run or figure sheet shows, by key (engine keys; labels from engine).
QUANTITIES: dict[str, Quantity] = {q.key: q for q in (
    _q("travel_mm", "bump: wheel centre up", "bump", "z", "Wheel travel", "mm", "0.0"),
    _q("rack_mm", {"iso": "rack to +Y (vehicle left)", "cevt": "rack to +Y (vehicle right)"},
       _PER_FRAME_Y_SHORT, "y", "Rack travel", "mm", "0.0"),
    _q("roll_deg", "body's left side up (ISO 8855), in either frame", "left side up",
       label="Roll angle", fmt="0.00"),
    _q("camber_deg", "top of the wheel outward", "top outward"),
    _q("toe_deg", "toe-in", "toe-in"),
    _q("track_mm", "wheel-centre track"),
    _q("track_ground_mm", "contact-centre track"),
    _q("kingpin_offset_wc_mm", "kingpin axis inboard of the wheel centre", "axis inboard"),
    _q("hub_trail_mm", "kingpin axis ahead of the wheel centre", "axis ahead"),
    _q("mechanical_trail_mm", "kingpin axis ahead of the contact centre", "axis ahead"),
    _q("wc_x_mm", _PER_FRAME_X, {"iso": "forward", "cevt": "rearward"}, "x",
       label="Wheel centre X displacement"),
    _q("rch_mm", "above ground", "above ground"),
    _q("kpi_deg", "top of the kingpin axis inward", "top inward"),
    _q("caster_deg", "top of the kingpin axis rearward", "top rearward"),
    _q("scrub_mm", "kingpin ground point inboard", "inboard"),
    _q("trail_mm", "kingpin ground point ahead", "ahead"),
    _q("ir", "wheel travel / damper compression"),
    _q("ir_spring", "wheel travel / spring compression"),
    _q("anti_dive_tan", "anti-dive (side-view slope)", "anti"),
    _q("anti_lift_tan", "anti-lift (side-view slope)", "anti"),
    _q("anti_dive_pct", "anti; needs cog_height_mm, brake_front_fraction", "anti",
       label="Anti-dive", unit="%"),
    _q("anti_lift_pct", "anti; needs cog_height_mm, drive_front_fraction", "anti",
       label="Anti-lift", unit="%"),
    _q("anti_squat_tan", "anti-squat (side-view slope, instant centre ahead and above)", "anti"),
    _q("anti_squat_pct", "anti; needs cog_height_mm, drive_front_fraction", "anti",
       label="Anti-squat", unit="%"),
    _q("steer_left_deg", "steers to the left", "to the left"),
    _q("steer_right_deg", "steers to the left", "to the left"),
    _q("steer_inner_deg", "magnitude, inner wheel of the turn"),
    _q("steer_outer_deg", "magnitude, outer wheel of the turn"),
    _q("steer_outer_ideal_deg", "exact Ackermann for the inner angle"),
    _q("ackermann_error_deg", "outer wheel steers more than ideal", "more than ideal"),
    _q("ackermann_radius_pct", "100 = ideal at the same turning radius", label="Ackermann at radius"),
    _q("turning_radius_mm", "turn centre to centre line, rear axle"),
    _q("kerb_diameter_mm", "outer front wheel, kerb to kerb"),
    _q("ackermann_pct", "100 = ideal Ackermann, 0 = parallel steer", label="Ackermann"),
    _q("arm_angle_deg", "track rod to steering arm"),
    _q("turning_curvature_per_m", "turning left; 1000 / turning radius, 0 straight ahead", "turning left",
       label="Turning curvature 1/R", unit="1/m"),
    _q("residual_mm", "largest constraint error", fmt=RESIDUAL_FORMAT),
    # roll (both wheels of the axle; engine.roll): the run sheets, and the sensitivity and
    # targets sheets' roll coefficients; rc_y and wc_x follow the sheet's frame
    *(_q(f"travel_{side}_mm", "bump: wheel up relative to the body", "bump") for side in ("left", "right")),
    _q("rc_y_mm", _PER_FRAME_Y, _PER_FRAME_Y_SHORT, "y"),
    *(q for side in ("left", "right") for q in (
        _q(f"camber_{side}_deg", "top of the wheel outward, to the body", "top outward"),
        _q(f"camber_ground_{side}_deg", "top of the wheel outward, to the ground line", "top outward"),
        _q(f"toe_{side}_deg", "toe-in", "toe-in"),
        _q(f"wc_x_{side}_mm", _PER_FRAME_X, _PER_FRAME_X_SHORT, "x"))),
    _q("steer_mean_deg", "axle steers to the left", "to the left"),
    _q("roll_steer_pct", "< 0: steers out of the turn (roll understeer)", fmt="0.0"),
    # the steering run's summary (engine.STEERING_SUMMARY): single values of the run
    # + = rack to +Y steers left in both frames: the value turns sign with the rack axis
    _q("rack_gain_deg_per_mm", {"iso": "steers left for rack to +Y (vehicle left)",
                                "cevt": "steers left for rack to +Y (vehicle right)"},
       "steers left for rack to +Y", axis="y", fmt="0.000"),
    _q("steering_ratio", "wheel turn / mean steer; needs rack_travel_per_rev_mm", fmt="0.0"),
    *(_q(f"{turn}_lock_{key}", plus, axis=axis) for turn in ("left", "right") for key, plus, axis in (
        ("rack_mm", "rack position at that lock", "y"), ("inner_deg", "magnitude", None),
        ("outer_deg", "magnitude", None), ("radius_mm", "", None), ("kerb_diameter_mm", "", None))),
)}

# the bump-steer map's charted changes from design height (addin.sheets.steps.CHANGES):
# the unit, sign and axis of the characteristic they are the change of
QUANTITIES.update({key: Quantity(key, label, QUANTITIES[base].unit,
                                  {f: f"from design height at the same rack; + {QUANTITIES[base].plus_in(f)}"
                                   for f in FRAMES},
                                  QUANTITIES[base].short, QUANTITIES[base].axis, QUANTITIES[base].number_format)
                   for key, (base, label) in CHANGES.items()})

#: Quantities a design-value table sums up over the whole run instead of at a step:
#: key -> (words for the row, function of the column's values). Shown in the first
#: value column.
WHOLE_RUN = {"residual_mm": (", largest", max)}

#: Quantities of one value per run (a run's ``result["summary"]``: the steering package).
ONE_PER_RUN = frozenset(engine.STEERING_SUMMARY) | {"roll_steer_pct"}

#: Reasons a value may be missing, shown in its cell.
MISSING = {"anti_dive_pct": "needs CoG, brake",
           "anti_lift_pct": "needs CoG, drive",
           "anti_squat_pct": "needs CoG, drive",
           "ackermann_pct": "0/0 at rack 0",
           "ackermann_radius_pct": "0/0 at rack 0",
           "turning_radius_mm": "straight ahead",
           "kerb_diameter_mm": "straight ahead",
           "steering_ratio": "needs rack per rev"}

def quantity(key: str) -> Quantity:
    """The quantity of ``key``; a solved hardpoint coordinate ``hp9_x`` is one too, a key
    of the engine's with no entry here takes the engine's label and unit, and a
    qualified key (``toe_deg@-41.3``: one line of a map, at rack -41.3 mm; ``hp9_x@left``:
    a point of one wheel of a roll run) is its quantity's, the qualifier added to its
    label ("Toe, rack -41.3 mm", "hp9 X, left")."""
    if key in QUANTITIES:
        return QUANTITIES[key]
    base, at, where = key.partition("@")
    if at:
        q = quantity(base)
        rack = rack_of(key)
        where = f"rack {signed(rack[1])} mm" if rack else where
        return Quantity(key, f"{q.label}, {where}", q.unit, q.plus, q.short, q.axis, q.number_format)
    if key in engine.CHARACTERISTICS:
        c = engine.CHARACTERISTICS[key]
        return Quantity(key, c.label, c.unit)
    code, _, axis = key.rpartition("_")
    if code.startswith("hp") and axis in ("x", "y", "z"):
        return Quantity(key, f"{code} {axis.upper()}", "mm", "", "", axis, "0.0")
    return Quantity(key, key, "-")


def base_key(key: str) -> str:
    """``toe_deg`` of ``toe_deg@-41.3``; an unqualified key is its own."""
    return key.partition("@")[0]


def key_in_frame(key: str, frame: str, source: str = "iso") -> str:
    """``key`` with its rack position (:func:`at_rack`) given in ``source`` turned into
    ``frame`` (a rack position is a Y component: its sign follows the frame)."""
    found = rack_of(key)
    if found is None:
        return key
    base, rack = found
    return at_rack(base, QUANTITIES["rack_mm"].in_frame(rack, frame, source))


def matching(pattern: str, keys) -> list[str]:
    """The keys of ``keys`` a pattern stands for: itself, or every key starting with it
    when it ends in ``*`` (``toe_deg@*``: every rack position of a map)."""
    if pattern.endswith("*"):
        return [k for k in keys if k.startswith(pattern[:-1])]
    return [pattern] if pattern in keys else []


MINUS = "\u2212"


def signed(value: float, plus: bool = False) -> str:
    """``value`` for a text (a header, a label): a minus sign (U+2212) instead of the
    hyphen, at which LibreOffice and Excel would break the line ("At rack -" / "82.6 mm")."""
    text = f"{value:+g}" if plus else f"{value:g}"
    return text.replace("-", MINUS)


def gain_format(value: float | None) -> str:
    """Number format showing ``value`` to 3 significant figures (at least 0 decimals)."""
    if value is None or value == 0 or not math.isfinite(value):
        return "0.00"
    decimals = max(0, 2 - math.floor(math.log10(abs(value))))
    return "0" if decimals == 0 else "0." + "0" * min(decimals, 6)


# --- run kinds ----------------------------------------------------------------------

@record(frozen=True)
class Graph:
    """One chart: lines of ``keys`` over ``x`` (default: the kind's x, on its range).

    ``axis``: name of the y axis when several keys share it (the unit is added);
    ``legend``: legend words per key; ``dashed``: keys drawn dashed (reference curves);
    ``wheel``: the values are the design wheel's, so the title names it. A key ending in
    ``*`` draws every table column starting with it (a map: ``"toe_deg@*"`` is one line
    per rack position, ``toe_deg@-41.3``, ...); ``split``: one chart per such column
    instead (a figure comparing maps: one chart per rack position, a line per run).
    """

    title: str
    keys: tuple[str, ...]
    x: str | None = None
    axis: str = ""
    legend: tuple[str, ...] = ()
    dashed: tuple[str, ...] = ()
    wheel: bool = False
    split: bool = False


@record(frozen=True)
class SummaryColumn:
    """A value column of a run sheet's design-value table.

    ``source``: "design" (the step at x = 0), "min" / "max" (the first / last step), or
    "gain" (the engine's gains, unit = the quantity's unit + "/m"). A key of the run's
    summary (``result["summary"]``, one value per run) shows in the first column
    whatever its source. ``header(lo, hi)``:
    its header on a run sheet (lo, hi: the run's x range); ``short``: the words added to
    a characteristic's name in a figure sheet's comparison ("at design", "gain").
    """

    key: str
    source: str
    header: Callable[[float, float], str]
    short: str = ""


@record(frozen=True)
class RunKind:
    """Everything the sheets need to know about one kind of run.

    ``x_range(settings)``: the x axis (lo, hi) from the run's settings (key -> value);
    ``summary_keys``: rows of the design-value table, in order (a key ending in ``*``
    stands for every matching column, see :func:`matching`); ``columns``: its value
    columns; ``chart_columns``: charts side by side on a run sheet; ``notes``: said under
    the design-value table. ``per_step(result)``: the engine result's ``to_dict()`` as
    one table of steps (``addin.sheets.steps``; None: it is one already). ``gain_units``:
    unit of the gain of each (base) key that has one, per ``gain_per`` ("m" of wheel
    travel, "deg" of roll). ``printed``: keys of the per-step table printed with the
    design values (default: every charted key). ``figure_graphs`` / ``figure_summary_keys``:
    the charts and comparison rows of the figure sheet (default: those of the run sheet).
    """

    name: str
    letter: str
    x_key: str
    x_range: Callable[[Mapping[str, float]], tuple[float, float]]
    graphs: tuple[Graph, ...]
    summary_keys: tuple[str, ...]
    columns: tuple[SummaryColumn, ...]
    figure_sheet: str
    chart_columns: int = 3
    notes: tuple[str, ...] = field(default_factory=tuple)
    per_step: Callable[[dict], dict] | None = None
    gain_units: Mapping[str, str] = field(default_factory=dict)
    gain_per: str = "m"
    printed: tuple[str, ...] = ()
    figure_graphs: tuple[Graph, ...] = ()
    figure_summary_keys: tuple[str, ...] = ()

    @property
    def title(self) -> str:
        return self.name.capitalize()

    def steps(self, result: dict) -> dict:
        """The run's result as one table of steps (see ``per_step``)."""
        return self.per_step(result) if self.per_step else result

    def gain_unit(self, key: str) -> str | None:
        """Unit of the gain of ``key`` (a qualified key: of its base), None without one."""
        return self.gain_units.get(base_key(key))

    @property
    def figure(self) -> tuple[Graph, ...]:
        """The graphs of the kind's figure sheet."""
        return self.figure_graphs or self.graphs

    @property
    def figure_summary(self) -> tuple[str, ...]:
        """The rows of the figure sheet's comparison table."""
        return self.figure_summary_keys or self.summary_keys

    def graph_keys(self, available: list[str], graphs: tuple[Graph, ...] | None = None) -> list[str]:
        """The keys of ``available`` the graphs (default: the run sheet's) draw (x keys of
        graphs included, a key ending in ``*`` standing for every key it starts), in
        graph order."""
        keys = []
        for graph in self.graphs if graphs is None else graphs:
            for wanted in ((graph.x,) if graph.x else ()) + graph.keys:
                keys += [k for k in matching(wanted, available) if k not in keys]
        return keys

    def printed_keys(self, available: list[str]) -> list[str]:
        """The keys of ``available`` printed with the design values, in order."""
        if not self.printed:
            return self.graph_keys(available)
        keys = []
        for wanted in self.printed:
            keys += [k for k in matching(wanted, available) if k not in keys]
        return keys


def _design(lo: float, hi: float) -> str:
    return "At design"


def _gain(lo: float, hi: float) -> str:
    return "Gain per m travel"


VERTICAL = RunKind(
    name="vertical", letter="v", x_key="travel_mm",
    x_range=lambda s: (min(float(s["rebound_mm"]), 0.0), max(float(s["bump_mm"]), 0.0)),
    graphs=(
        Graph("Camber angle", ("camber_deg",)),
        Graph("Toe angle (bump steer)", ("toe_deg",)),
        Graph("Track width", ("track_mm",)),
        Graph("Wheel centre X displacement", ("wc_x_mm",)),
        Graph("Roll centre height", ("rch_mm",)),
        Graph("Kingpin inclination", ("kpi_deg",)),
        Graph("Caster angle", ("caster_deg",)),
        Graph("Scrub radius", ("scrub_mm",)),
        Graph("Caster trail", ("trail_mm",)),
        Graph("Installation ratio", ("ir",)),
        Graph("Spring installation ratio", ("ir_spring",)),     # double wishbone
        Graph("Anti-squat", ("anti_squat_tan",)),               # rear axle
    ),
    summary_keys=("camber_deg", "toe_deg", "track_mm", "track_ground_mm", "wc_x_mm", "rch_mm",
                  "kpi_deg", "caster_deg", "scrub_mm", "trail_mm", "kingpin_offset_wc_mm",
                  "hub_trail_mm", "mechanical_trail_mm", "ir", "ir_spring", "anti_dive_tan",
                  "anti_lift_tan", "anti_dive_pct", "anti_lift_pct", "anti_squat_tan",
                  "anti_squat_pct", "residual_mm"),
    columns=(SummaryColumn("design", "design", _design, "at design"),
             SummaryColumn("gain", "gain", _gain, "gain")),
    figure_sheet="Vertical figure",
    gain_units={k: u for k, u in engine.GAIN_UNITS.items() if u.endswith("/m")},
)

STEERING = RunKind(
    name="steering", letter="s", x_key="rack_mm",
    x_range=lambda s: (-float(s["rack_travel_mm"]), float(s["rack_travel_mm"])),
    graphs=(
        Graph("Steer angle, inner and outer wheel", ("steer_inner_deg", "steer_outer_deg"),
              axis="Steer angle", legend=("inner", "outer")),
        Graph("Outer over inner angle, against ideal Ackermann",
              ("steer_outer_deg", "steer_outer_ideal_deg"), x="steer_inner_deg",
              axis="Outer wheel angle", legend=("outer", "ideal Ackermann"),
              dashed=("steer_outer_ideal_deg",)),
        Graph("Ackermann", ("ackermann_pct",)),
        Graph("Ackermann error", ("ackermann_error_deg",)),
        Graph("Turning curvature 1/R (R: turning-circle radius)", ("turning_curvature_per_m",)),
        Graph("Track rod to steering arm angle", ("arm_angle_deg",), wheel=True),
        Graph("Camber angle", ("camber_deg",), wheel=True),
        Graph("Wheel centre X displacement", ("wc_x_mm",), wheel=True),
        Graph("Kingpin inclination", ("kpi_deg",), wheel=True),
        Graph("Caster angle", ("caster_deg",), wheel=True),
    ),
    summary_keys=("steer_inner_deg", "steer_outer_deg", "steer_outer_ideal_deg", "ackermann_error_deg",
                  "ackermann_pct", "ackermann_radius_pct", "turning_radius_mm", "kerb_diameter_mm",
                  "rack_gain_deg_per_mm", "steering_ratio",
                  *(f"{turn}_lock_{key}" for turn in ("left", "right") for key in
                    ("rack_mm", "inner_deg", "outer_deg", "radius_mm", "kerb_diameter_mm")),
                  "arm_angle_deg", "camber_deg", "toe_deg", "wc_x_mm", "kpi_deg", "caster_deg",
                  "track_mm", "residual_mm"),
    columns=(SummaryColumn("design", "design", _design, "at design"),
             SummaryColumn("min", "min", lambda lo, hi: f"At rack {signed(lo)} mm", "at rack -T"),
             SummaryColumn("max", "max", lambda lo, hi: f"At rack {signed(hi, True)} mm", "at rack +T")),
    figure_sheet="Steering figure",
    notes=("Camber, toe, wheel-centre X, KPI, caster, arm angle: the design wheel's (side on Input).",
           "Turning curvature 1/R is charted, as R is infinite straight ahead; R: per-step table."),
    per_step=steering_steps,
)

_SIDES = ("left wheel", "right wheel")
ROLL = RunKind(
    name="roll", letter="r", x_key="roll_deg",
    x_range=lambda s: (-float(s["roll_deg"]), float(s["roll_deg"])),
    graphs=(
        Graph("Camber to ground", ("camber_ground_left_deg", "camber_ground_right_deg"),
              axis="Camber to ground", legend=_SIDES),
        Graph("Toe (roll steer per wheel)", ("toe_left_deg", "toe_right_deg"), axis="Toe", legend=_SIDES),
        Graph("Roll centre height", ("rch_mm",)),
        Graph("Roll centre lateral position", ("rc_y_mm",)),
        Graph("Camber to body", ("camber_left_deg", "camber_right_deg"), axis="Camber to body",
              legend=_SIDES),
        Graph("Mean steer angle (roll steer)", ("steer_mean_deg",)),
        Graph("Wheel travel relative to the body", ("travel_left_mm", "travel_right_mm"),
              axis="Wheel travel", legend=_SIDES),
        Graph("Track width", ("track_mm", "track_ground_mm"), axis="Track width",
              legend=("wheel centres", "contact centres")),
        Graph("Wheel centre X displacement", ("wc_x_left_mm", "wc_x_right_mm"),
              axis="Wheel centre X", legend=_SIDES),
    ),
    summary_keys=("camber_ground_left_deg", "camber_ground_right_deg", "toe_left_deg", "toe_right_deg",
                  "steer_mean_deg", "roll_steer_pct", "rch_mm", "rc_y_mm", "camber_left_deg",
                  "camber_right_deg", "track_mm", "track_ground_mm", "wc_x_left_mm", "wc_x_right_mm",
                  "residual_mm"),
    columns=(SummaryColumn("design", "design", _design, "at design"),
             SummaryColumn("gain", "gain", lambda lo, hi: "Gain per deg of roll", "per deg")),
    figure_sheet="Roll figure",
    notes=("Both wheels (the design wheel and its mirror), each solved on its own; rack at 0.",
           "Gains: secant over -1..+1 deg of roll; roll centre height and tracks: 0..+1 deg."),
    per_step=roll_steps,
    gain_units={k: u for k, u in engine.ROLL_GAIN_UNITS.items() if u.endswith("/deg")},
    gain_per="deg",
    printed=("camber_ground_left_deg", "camber_ground_right_deg", "toe_left_deg", "toe_right_deg",
             "rch_mm", "rc_y_mm", "steer_mean_deg"),
)

MAP = RunKind(
    name="map", letter="m", x_key="travel_mm", x_range=VERTICAL.x_range,
    graphs=tuple(Graph(f"{label}, per rack position" if key != "toe_change_deg" else
                       "Bump steer: toe change, per rack position", (f"{key}@*",), axis=label)
                 for key, (_, label) in CHANGES.items()),
    summary_keys=tuple(f"{key}@*" for key in engine.MAP_KEYS) + ("residual_mm",),
    columns=(SummaryColumn("design", "design", lambda lo, hi: "At design height", "at design"),
             SummaryColumn("min", "min", lambda lo, hi: f"At rebound {signed(lo)} mm", "at rebound"),
             SummaryColumn("max", "max", lambda lo, hi: f"At bump {signed(hi, True)} mm", "at bump"),
             SummaryColumn("gain", "gain", _gain, "gain")),
    figure_sheet="Map figure",
    notes=("One line per rack position (mm, this sheet's frame): set at design height, then held.",
           "Charts: change from design height at the same rack. Gains: secant over -10..+10 mm."),
    per_step=map_steps,
    gain_units={k: f"{engine.CHARACTERISTICS[k].unit}/m" for k in engine.MAP_KEYS},
    printed=("toe_change_deg@*",),
    figure_graphs=(Graph("Bump steer: toe change", ("toe_change_deg@*",), axis="Toe change", split=True),
                   Graph("Camber change", ("camber_change_deg@*",), axis="Camber change", split=True)),
    figure_summary_keys=("toe_deg@*", "camber_deg@*", "residual_mm"),
)

#: Every run kind, by name. Add a kind here (and its engine call in ``SOLVERS``).
RUN_KINDS: dict[str, RunKind] = {k.name: k for k in (VERTICAL, STEERING, ROLL, MAP)}
KINDS = tuple(RUN_KINDS)
FIGURE_SHEETS = {k.name: k.figure_sheet for k in RUN_KINDS.values()}
X_KEYS = {k.name: k.x_key for k in RUN_KINDS.values()}
#: How each run kind is solved (the buttons, the headless commands and the worksheet
#: functions alike): kind -> f(design, steering mode) -> the engine's result.
SOLVERS = {"vertical": lambda design, mode: engine.vertical(design),
           "steering": lambda design, mode: engine.steering(design, mode=mode),
           "roll": lambda design, mode: engine.roll(design),
           "map": lambda design, mode: engine.bump_steer_map(design)}

