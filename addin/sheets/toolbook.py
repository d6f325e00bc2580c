"""The tool workbook's fixed sheets: Cover and Input (thesis Table 3.1), and reading Input.

Input holds, as in the thesis:

* the buttons Read, Vertical, Steering, Roll, Map, Export, Sensitivity and Solve
  targets in row 3 (left, in view on a small screen);
* the settings table at A6 (header row 6, one setting per row from row 7): A setting,
  B value, C unit, D key (the engine's setting name; read back by key, so rows may be
  moved). Every value cell carries a note explaining the setting, its unit and sign,
  and a data validation (a list for the frame and the steering mode, limits for the
  numbers);
* the hardpoint table at F6 (header row 6, hardpoints from row 7): F name, G code,
  H comment, I X, J Y, K Z in mm, in the frame named by the ``frame`` setting (``cevt``
  for a CEVT template: X rearward, Y right, Z up), L body (optional: a body of the
  suspension type - MacPherson knuckle, chassis, rack or strut; double wishbone knuckle,
  chassis, rack, lower_wishbone or upper_wishbone - for a point that is not one of the
  engine's, so it moves with that body; blank = carried through unchanged).

The suspension type and its options are settings too (``suspension``, ``axle``,
``steered``, ``damper_on``, ``spring_on``; and ``template_sheet``, the template sheet the
hardpoints came from): Read sets them from the template sheet it reads
(:func:`template_settings`), and they may be edited like any other setting.

The cells a user edits (setting values, coordinates, bodies) have Excel's Input style.
The sheet prints on one landscape page.
"""

from __future__ import annotations

from dataclasses import field

from engine.design import AXLES
from engine.frames import FRAMES
from engine.errors import DesignError, quoted
from engine.mechanisms import DEFAULT, MECHANISMS
from engine.mechanisms.double_wishbone import ON
from engine.records import record
from engine.settings import RANGES, TRAVEL_AT, Range, check_racks, rack_positions
from engine.sweeps import STEER_MODES

from addin.errors import WorkbookError
from addin.sheets import suspension as types
from addin.sheets.kinds import QUANTITIES
from addin.sheets.layout import fit
from addin.sheets.spec import Block, ButtonSpec, SheetSpec, Validation, Value, cell
from addin.templateio.template import (DESIGN_KEYS, HardpointRow, HardpointTable, hardpoints_from_grid,
                                       number)
from addin.sheets.tables import Grid

COVER = "Cover"
INPUT = "Input"
SETTINGS_ROW = 6          # header row of the settings table
SETTINGS_COL = 1          # column A
HARDPOINTS_ROW = 6        # header row of the hardpoint table
HARDPOINTS_COL = 6        # column F
BODY_COL = HARDPOINTS_COL + 6
YES_NO = ("yes", "no")
BUTTON_ROW = 3
BUTTON_GAP_PX = 126       # buttons 120 px wide, 6 px apart, from the left edge


@record(frozen=True)
class Setting:
    """One row of the settings table: engine key, label, unit, default and explanation.

    ``choices``: the words a text setting may take (``blank_default``: a blank cell is
    the default); a number's range is the engine's (:attr:`range`,
    ``engine.settings.RANGES``); ``text``: free text (no validation); ``engine``: an engine setting
    (False for the frame, the steering mode and the design's type and options, which
    choose how Input is read, go into the design JSON beside the settings or choose the
    analysis); ``racks``: a list of rack positions ("-40, 0, 40"), given in the frame of
    the hardpoints."""

    key: str
    label: str
    unit: str
    default: Value
    note: str
    required: bool = True
    choices: tuple[str, ...] = ()
    engine: bool = True
    racks: bool = False
    text: bool = False
    blank_default: bool = True

    @property
    def range(self) -> Range | None:
        """The engine's range of this number setting (None for a word, text or rack list)."""
        return RANGES.get(self.key)

    @property
    def whole(self) -> bool:
        return self.range is not None and self.range.whole

    def parse(self, value: Value, where: str, number=number) -> Value:
        """The value of a cell of this setting, checked (``where`` names the cell in the
        error): a word of ``choices`` in lower case (yes / no also from a TRUE / FALSE
        cell), the text of a free-text setting, a number (an int if ``whole``) read by
        ``number(value, where)`` (default: ``templateio.template.number``, the workbook
        cell rule; the worksheet functions pass their own); a blank cell gives None for
        an optional setting and the default for a required one with a blank default, and
        is refused otherwise; rack positions come back as typed (the caller reads them in
        their frame)."""
        if isinstance(value, bool) and self.choices == YES_NO:
            return "yes" if value else "no"
        if value is None or isinstance(value, str) and not value.strip():
            if not self.required:
                return None
            if self.choices and self.blank_default:
                return self.default
            unit = "" if self.unit == "-" or self.choices else f" in {self.unit}"
            raise WorkbookError(f"{where}: the cell is empty, a value{unit} is needed")
        if self.racks:
            return value
        if self.text:
            return str(value).strip()
        if self.choices:
            word = str(value).strip().lower()
            if word not in self.choices:
                raise WorkbookError(f"{where}: {quoted(value)} is not one of {', '.join(self.choices)}")
            return word
        x = number(value, where)
        return int(x) if self.whole and x == int(x) else x

    def validation(self, ref: str) -> Validation | None:
        """The data validation of this setting's value cell ``ref``: a list of the words,
        or the engine's range of the number (None for free text and a list of rack
        positions)."""
        if self.text or self.racks:
            return None
        if self.choices:
            return Validation(ref, "list", self.choices, title=self.label,
                              prompt=f"One of: {', '.join(self.choices)}",
                              error=f"{self.label}: type one of {', '.join(self.choices)}")
        r = self.range
        kind = "a whole number" if r.whole else "a number"
        return Validation(ref, "whole" if r.whole else "decimal", minimum=r.lo, maximum=r.hi,
                          minimum_open=r.lo_open, maximum_open=r.hi_open,
                          title=self.label, prompt=f"{kind.capitalize()} {r.words}",
                          error=f"{self.label}: {kind} {r.words}")


SETTINGS = (
    Setting("frame", "Coordinate frame", "-", "cevt",
            "Frame of the hardpoint table: cevt = CEVT design axes (X rearward, Y right, "
            "Z up), as in the CEVT template; iso = ISO 8855 (X forward, Y left, Z up).",
            choices=FRAMES, engine=False, blank_default=False),
    Setting("bump_mm", "Bump travel", "mm", 80,
            "Wheel-centre travel upward from the design position to full bump (positive)."),
    Setting("rebound_mm", "Rebound travel", "mm", -110,
            "Wheel-centre travel from the design position to full rebound (negative)."),
    Setting("steps", "Steps", "-", 50,
            "Number of intervals from rebound to bump (and from full rack travel one way to "
            "the other); the design position 0 is always added. More steps give smoother "
            "curves and take longer."),
    Setting("rack_travel_mm", "Rack travel", "mm", 82.6,
            "Steering rack travel from the centre position to one end."),
    Setting("tyre_loaded_radius_mm", "Tyre loaded radius", "mm", 331.8,
            "Radius of the tyre under the design load: wheel centre to contact point."),
    Setting("wheelbase_mm", "Wheelbase", "mm", 2730,
            "Wheelbase of the vehicle, used for the ideal Ackermann angle."),
    Setting("static_camber_deg", "Static camber angle", "deg", -0.9,
            "Camber at the design position; positive when the top of the wheel leans "
            "outward (ISO 8855). Sets the spin axis of the wheel."),
    Setting("static_toe_deg", "Static toe angle", "deg", 0.04,
            "Toe at the design position; positive = toe-in. Sets the spin axis of the wheel."),
    Setting("tolerance", "Tolerance", "mm", 1e-6,
            "Largest constraint residual a solved step may keep, mm (at least 1e-10: double "
            "precision cannot converge a step to less; less than 1)."),
    Setting("max_iterations", "Max iterations", "-", 100,
            "Newton iterations allowed for one step before it is retried in smaller pieces."),
    Setting("max_time_s", "Max time", "s", 60,
            "Wall time allowed for one run; the run stops there and keeps what converged."),
    Setting("cog_height_mm", "CoG height", "mm", None,
            "Optional: height of the centre of gravity above ground, for % anti-dive and "
            "% anti-lift. Leave blank if unknown.", required=False),
    Setting("brake_front_fraction", "Brake force on front axle", "-", None,
            "Optional: fraction (0..1) of the braking force on the front axle, for % "
            "anti-dive. Leave blank if unknown.", required=False),
    Setting("drive_front_fraction", "Drive force on front axle", "-", None,
            "Optional: fraction (0..1) of the driving force on the front axle, for % "
            "anti-lift (0 for rear-wheel drive). Leave blank if unknown.", required=False),
    Setting("steer_mode", "Steering mode", "-", "ground",
            "Constraint of the steering run: ground = the tyre contact centre stays at ground "
            "height (default); thesis = the ball joint keeps its height, as the thesis did.",
            choices=tuple(STEER_MODES), engine=False),
    # where travel is measured; the roll run, the bump-steer map and the steering package
    Setting("travel_at", "Travel measured at", "-", "wheel_centre",
            "Where wheel travel is measured, in the vertical run, the roll run and the map "
            "(bump + = up): wheel_centre = the wheel centre's height (as the thesis); "
            "contact_patch = the tyre contact centre's height (as Lotus SHARK and ADAMS/Car).",
            choices=TRAVEL_AT),
    Setting("roll_deg", "Roll angle range", "deg", 3.0,
            "Roll run: the body rolls from -this to +this angle (more than 0, at most 15 deg), "
            "both wheels solved. + roll = the body's left side up relative to the ground "
            "(ISO 8855, the roll of a left turn): the left wheel travels -(T/2) tan(roll) "
            "relative to the body, the right one +(T/2) tan(roll), T = contact-centre track."),
    Setting("roll_steps", "Roll steps", "-", 20,
            "Roll run: number of intervals from -roll to +roll; roll 0 is always a step."),
    Setting("map_rack_mm", "Map rack positions", "mm", None,
            "Optional: rack positions of the bump-steer map, mm, e.g. -82.6, -41.3, 0, 41.3, "
            "82.6 (at most 25, each within +-rack travel), in the frame of the hardpoints "
            "(cevt: + = rack to +Y, the vehicle's right; iso: + = to the left). Blank: -T, "
            "-T/2, 0, T/2, T with T = rack travel. A toe-link axle (steered = no) has the one "
            "rack position 0.", required=False, racks=True),
    Setting("tyre_width_mm", "Tyre width", "mm", None,
            "Optional: tyre width, added to the kerb-to-kerb turning-circle diameter. "
            "Blank: the diameter is that of the tyre's centre plane.", required=False),
    Setting("rack_travel_per_rev_mm", "Rack travel per steering-wheel turn", "mm", None,
            "Optional c-factor: rack travel per turn of the steering wheel, mm/rev, for the "
            "overall steering ratio 360 / (c x rack gain). Blank: no ratio.", required=False),
    # the design's type and options (design JSON keys); Read sets them from the template
    Setting("suspension", "Suspension type", "-", DEFAULT,
            "Suspension type: macpherson (strut: hp7 top mount, hp44 damper bottom) or "
            "double_wishbone (upper wishbone hp53/hp54/hp56, damper hp94-hp57, spring "
            "hp60-hp61). Read sets it from the template sheet (HP list Front MacP Current, "
            "HP list Front DW Current, HP list Rear DW Current).",
            choices=tuple(MECHANISMS), engine=False),
    Setting("axle", "Axle", "-", None,
            "front or rear. A rear axle reports anti-squat (% with CoG height and drive force "
            "on front axle) instead of anti-dive / anti-lift. Blank: front, or rear when the "
            "design is not steered. Read sets it from the template sheet.",
            required=False, choices=AXLES, engine=False),
    Setting("steered", "Steered (tie rod on a rack)", "-", None,
            "yes: hp14 is the tie rod's inner point on the steering rack; no: hp14 is a toe "
            "link's inner point fixed to the body (a rear axle) - there is no steering run. "
            "Blank: yes for a front axle, no for a rear one.",
            required=False, choices=YES_NO, engine=False),
    Setting("damper_on", "Damper lower end on", "-", None,
            "Double wishbone only: the body carrying the damper's lower end hp94 - lower "
            "(wishbone), upper (wishbone) or knuckle. Blank: lower. Leave blank for a "
            "MacPherson.", required=False, choices=tuple(ON), engine=False),
    Setting("spring_on", "Spring lower end on", "-", None,
            "Double wishbone only: the body carrying the spring's lower end hp60 - lower, "
            "upper or knuckle. Blank: where the damper is. Leave blank for a MacPherson.",
            required=False, choices=tuple(ON), engine=False),
    Setting("template_sheet", "Template sheet", "-", None,
            "The template sheet Read reads and Export writes; Read sets it to the sheet it "
            "read. Blank: found in the template (HP list Front MacP Current, else its one "
            "HP list Front/Rear DW Current sheet); type a name to choose among several.",
            required=False, engine=False, text=True),
)
#: Input's settings that Read always takes from the template (blank when not stated).
FROM_TEMPLATE = (*DESIGN_KEYS, "template_sheet")

#: Settings an Input sheet made by an earlier version may lack (their defaults apply).
ADDED_LATER = ("steer_mode", "travel_at", "roll_deg", "roll_steps", "map_rack_mm", "tyre_width_mm",
               "rack_travel_per_rev_mm", *FROM_TEMPLATE)

INPUT_BUTTONS = tuple(ButtonSpec(label, command, f"A{BUTTON_ROW}", i * BUTTON_GAP_PX)
                      for i, (label, command) in enumerate((
                          ("Read", "read"), ("Vertical", "vertical"), ("Steering", "steering"),
                          ("Roll", "roll"), ("Map", "map"),
                          ("Export", "export"),
                          ("Sensitivity", "sensitivity"),
                          ("Solve targets", "targets"))))

COVER_TEXT = [
    "Suspension kinematics - MacPherson and double wishbone (after Yang, Chalmers 2019)",
    "",
    "How to use it",
    "1. Input: click Read and pick the CEVT template (sheet 'HP list Front MacP Current', for",
    "   a double wishbone 'HP list Front DW Current' or 'HP list Rear DW Current'); its",
    "   hardpoints appear in the hardpoint table, the suspension type and its options in the",
    "   settings. Check the settings (each has a note). A rear axle with a toe link has no",
    "   steering run.",
    "2. Click Vertical, Steering, Roll (both wheels, opposite travel) or Map (bump steer at",
    "   several rack positions) and type a comment (left empty, it lists what changed since",
    "   the previous run of that kind). Each run lands on its own sheet, named from its",
    "   finish time and kind ('13 05 01 v' = vertical run at 13:05:01; 's' steering, 'r' roll,",
    "   'm' map): charts, design values and gains, settings, hardpoints, per-step table.",
    "3. Vertical / Steering / Roll / Map figure: type 1 in the Plot column of the runs to",
    "   compare and click Plot; Delete removes the figures. Each figure sheet keeps its own",
    "   copy of the plotted data.",
    "4. Export writes the hardpoints of Input back into the template, in the next free",
    "   columns with the date and a comment; nothing in the template is overwritten.",
    "5. Which hardpoint to move: Sensitivity lists, per coordinate, how much each value",
    "   changes per mm (colours: the strong levers), and the spread for your tolerances.",
    "   Targets: type what to reach and what may move, click Solve targets; the proposal",
    "   sheet ('13 05 01 t') shows the move and the curves before/after; Apply proposal",
    "   copies it into Input.",
    "",
    "Headless (no Excel): suskin read TEMPLATE TOOL | suskin vertical TOOL --comment TEXT |",
    "suskin steering TOOL | suskin roll TOOL | suskin map TOOL | suskin plot TOOL |",
    "suskin export TOOL TEMPLATE | suskin sensitivity TOOL | suskin targets TOOL |",
    "suskin apply TOOL RUN | suskin run TEMPLATE -o RESULTS.xlsx (all in one go).",
    "",
    "Frames and signs: every number on a run or figure sheet is in the frame of the",
    "hardpoints on Input (CEVT: X rearward, Y right, Z up; or ISO 8855), mm and deg, so",
    "wheel-centre X and rack travel agree in sign with the hardpoint columns. Each sheet",
    "states its frame; its '+ means' column and axis titles give every sign (camber +",
    "top outward, toe + toe-in, KPI + top inward, caster + top rearward, roll + the body's",
    "left side up, ...).",
    "The bundled example vehicle is a SYNTHETIC STAND-IN, not CEVT data.",
    "The double-wishbone examples are Project Chrono's generic front set (BSD-3-Clause) and",
    "a SYNTHETIC rear axle.",
]
DESIGN_LINE = "Design on Input: "


def cover_spec(design: tuple[str, str] = ("", "")) -> SheetSpec:
    """The Cover sheet: what the tool does and how to use it; ``design``: what Read put on
    Input - (its type and axle, where it came from) - said in the lines below the title."""
    kind, source = design
    lines = [COVER_TEXT[0], DESIGN_LINE + (kind or "none yet - click Read on Input"), source, *COVER_TEXT[1:]]

    def style(i: int, line: str) -> str:
        if i == 0:
            return "title"
        if line == "How to use it" or line.startswith(DESIGN_LINE):
            return "heading"
        return "warning" if "STAND-IN" in line or "SYNTHETIC" in line else "body"
    return SheetSpec(COVER, blocks=[Block(cell(i + 1, 1), [[line]], style(i, line), fit=False)
                                    for i, line in enumerate(lines) if line],
                     column_widths={"A": 100}, print_areas=[f"A1:A{len(lines)}"])


def cover_design(table: HardpointTable, settings: dict[str, Value], source: str) -> tuple[str, str]:
    """The Cover's design lines after Read: ("double wishbone, rear axle", "13 hardpoints
    from example.xlsx, sheet 'HP list Rear DW Current'") (``settings``: Input's after Read)."""
    axle = settings.get("axle") or ("rear" if settings.get("steered") == "no" else "front")
    return (types.words(table.suspension, axle),
            f"{len(table.rows)} hardpoints from {source}, sheet '{table.sheet}'")


def input_spec(settings: dict[str, Value], hardpoints: list[HardpointRow],
               bodies: dict[str, str] | None = None, source: str = "") -> SheetSpec:
    """The Input sheet with ``settings`` (key -> value) and the hardpoint rows; the Body
    column offers the bodies of the suspension type in ``settings``."""
    bodies = bodies or {}
    first = SETTINGS_ROW + 1
    notes = {cell(first + i, SETTINGS_COL + 1): f"{s.label} [{s.unit}]: {s.note}"
             for i, s in enumerate(SETTINGS)}
    choices = body_choices(settings.get("suspension"))
    notes[cell(HARDPOINTS_ROW, BODY_COL)] = (
        "Optional body of a point the engine does not know (" + ", ".join(choices) +
        "): it then moves with that body. Blank: carried through unchanged.")
    last_hp = HARDPOINTS_ROW + max(len(hardpoints), 1)
    last_setting = SETTINGS_ROW + len(SETTINGS)
    value_col, x_col = SETTINGS_COL + 1, HARDPOINTS_COL + 3
    validations = [v for i, s in enumerate(SETTINGS) if (v := s.validation(cell(first + i, value_col)))]
    validations.append(Validation(f"{cell(HARDPOINTS_ROW + 1, BODY_COL)}:{cell(last_hp, BODY_COL)}",
                                  "list", choices, title="Body",
                                  prompt="Optional: " + ", ".join(choices),
                                  error="Body: one of " + ", ".join(choices) + ", or blank"))
    spec = SheetSpec(
        INPUT,
        blocks=[
            Block("A1", [["Input"]], "title", fit=False),
            Block("A2", [["Check the settings (each value cell has a note), then Read / Vertical / "
                          "Steering / Roll / Map / Export. Coloured cells are yours to edit."
                          + (f" Hardpoints read from: {source}" if source else "")]], fit=False),
            Block(cell(SETTINGS_ROW - 1, SETTINGS_COL), [["Simulation settings"]], "heading", fit=False),
            Block(cell(SETTINGS_ROW, SETTINGS_COL), [["Setting", "Value", "Unit", "Key"]], "header"),
            Block(cell(first, SETTINGS_COL), [[s.label] for s in SETTINGS]),
            Block(cell(first, value_col), [[settings.get(s.key, s.default)] for s in SETTINGS], "input"),
            Block(cell(first, value_col + 1), [[s.unit, s.key] for s in SETTINGS]),
            Block(cell(HARDPOINTS_ROW - 1, HARDPOINTS_COL),
                  [["Hardpoints at design position [mm], frame as set in the settings"]],
                  "heading", fit=False),
            Block(cell(HARDPOINTS_ROW, HARDPOINTS_COL),
                  [["Name", "Code", "Comment", "X", "Y", "Z", "Body"]], "header"),
            Block(cell(HARDPOINTS_ROW + 1, HARDPOINTS_COL),
                  [[r.name, r.code, r.comment] for r in hardpoints]),
            Block(cell(HARDPOINTS_ROW + 1, x_col),
                  [[*r.xyz, bodies.get(r.code)] for r in hardpoints] or [[None] * 4], "input"),
        ],
        number_formats={f"{cell(HARDPOINTS_ROW + 1, x_col)}:{cell(last_hp, x_col + 2)}": "0.0"},
        notes=notes,
        column_widths={"A": 26, "B": 15, "C": 6, "D": 22, "E": 2, "F": 28, "G": 7,
                       "H": 14, "I": 10, "J": 10, "K": 10, "L": 10},
        buttons=list(INPUT_BUTTONS),
        print_areas=[f"A1:{cell(max(last_hp, last_setting), BODY_COL)}"],
        row_heights={BUTTON_ROW: 27.0},
        validations=validations,
    )
    return fit(spec)


def body_choices(suspension: Value) -> tuple[str, ...]:
    """The bodies a point of suspension type ``suspension`` may be put on (engine's list;
    the default type's for an unknown one)."""
    return MECHANISMS.get(str(suspension or "").strip().lower(), MECHANISMS[DEFAULT]).BODIES


@record(frozen=True)
class InputData:
    """What Input holds: the engine's settings (key -> value, blanks of optional ones
    left out), the frame, the hardpoint table, the bodies of extra points, the steering
    mode, the rack positions as typed (in Input's frame; ``settings`` holds them in the
    engine's), the design's type and options (design JSON keys: suspension, axle, steered
    and the type's options) and the template sheet the hardpoints came from (or None)."""

    frame: str
    settings: dict[str, float | int | str | tuple]
    table: HardpointTable
    bodies: dict[str, str]
    steer_mode: str = "ground"
    typed: dict[str, Value] = field(default_factory=dict)
    design: dict = field(default_factory=lambda: {"suspension": DEFAULT})
    template_sheet: str | None = None

    @property
    def suspension(self) -> str:
        return self.design["suspension"]

    @property
    def axle(self) -> str:
        """"front" or "rear", as the engine takes it (blank: rear when not steered)."""
        return self.design.get("axle") or ("front" if self.design.get("steered", True) else "rear")

    def design_dict(self) -> dict:
        """The design in the engine's dict form (design JSON)."""
        design = {"frame": self.frame, **self.design, "hardpoints": self.table.points(),
                  "settings": dict(self.settings)}
        if self.bodies:
            design["bodies"] = dict(self.bodies)
        return design


def design_keys(values: dict[str, tuple[Value, str]]) -> dict:
    """The design JSON's type keys from setting values (key -> (value, where)): suspension
    (default macpherson), axle, steered (True/False; blank: a rear axle is not steered)
    and the type's options; blanks left out. An option of another type is refused,
    naming where it is."""
    words = {}
    for s in SETTINGS:
        if s.key in DESIGN_KEYS and s.key in values:
            word = s.parse(*values[s.key])
            if word is not None:
                words[s.key] = word
    suspension = words.pop("suspension", DEFAULT)
    own = MECHANISMS[suspension].OPTION_NAMES
    for key in words:
        if key not in ("axle", "steered") and key not in own:
            raise WorkbookError(f"{values[key][1]}: {quoted(words[key])} applies to another "
                                f"suspension type, not to {suspension}; clear the cell")
    design = {"suspension": suspension, **words}
    if "steered" in words:
        design["steered"] = words["steered"] == "yes"
    elif words.get("axle") == "rear":
        design["steered"] = False
    return design


def raw_settings(grid: Grid) -> dict[str, tuple[Value, str]]:
    """key -> (value as in the cell, cell reference), found by the key column D."""
    found = {}
    keys = {s.key for s in SETTINGS}
    for r, values in enumerate(grid, start=1):
        key = values[SETTINGS_COL + 2] if len(values) > SETTINGS_COL + 2 else None
        if isinstance(key, str) and key.strip() in keys:
            value = values[SETTINGS_COL] if len(values) > SETTINGS_COL else None
            found[key.strip()] = (value, cell(r, SETTINGS_COL + 1))
    return found


def read_input(grid: Grid) -> InputData:
    """Settings and hardpoints of the Input sheet; errors name the cell and setting."""
    raw = raw_settings(grid)
    settings: dict[str, float | int | str | tuple] = {}
    words: dict[str, Value] = {}
    racks: dict[str, tuple[Value, str]] = {}
    for s in SETTINGS:
        if s.key not in raw:
            if s.key in ADDED_LATER:    # an Input sheet made before it existed: the default
                continue
            raise WorkbookError(f"{INPUT}: setting '{s.label}' ({s.key}) not found in column D")
        if s.key in DESIGN_KEYS:       # read together below (an option depends on the type)
            continue
        value, ref = raw[s.key]
        where = f"{INPUT}!{ref} ({s.key})"
        parsed = s.parse(value, where)
        if parsed is None:
            continue
        if s.racks:
            racks[s.key] = (parsed, where)
            continue
        if s.choices or s.text:
            words[s.key] = parsed
        if s.engine:
            settings[s.key] = parsed
    frame = words.get("frame", "cevt")
    for key, (value, where) in racks.items():
        try:
            settings[key] = rack_positions_iso(value, frame, settings.get("rack_travel_mm"), where)
        except DesignError as exc:
            raise WorkbookError(str(exc)) from None
    design = design_keys({key: (raw[key][0], f"{INPUT}!{raw[key][1]} ({key})") for key in DESIGN_KEYS
                          if key in raw})
    codes = [row[HARDPOINTS_COL] for row in grid[HARDPOINTS_ROW:] if len(row) > HARDPOINTS_COL]
    if not any(isinstance(code, str) and code.strip() for code in codes):
        raise WorkbookError(f"{INPUT}: no hardpoints in the table at "
                            f"{cell(HARDPOINTS_ROW, HARDPOINTS_COL)} - read a template first "
                            "(Read, or suskin read TEMPLATE TOOL)")
    suspension = design["suspension"]
    table = hardpoints_from_grid(grid, INPUT, MECHANISMS[suspension].REQUIRED_CODES)
    choices = body_choices(suspension)
    bodies = {}
    for row in table.rows:
        value = grid[row.row - 1][BODY_COL - 1] if len(grid[row.row - 1]) >= BODY_COL else None
        if value not in (None, ""):
            body = str(value).strip().lower()
            if body not in choices:
                raise WorkbookError(f"{INPUT}!{cell(row.row, BODY_COL)} ({row.code} body): "
                                    f"{quoted(value)} is not one of {', '.join(choices)} "
                                    f"(the bodies of a {types.name(suspension)})")
            bodies[row.code] = body
    return InputData(frame, settings, table, bodies, words.get("steer_mode", "ground"),
                     {key: value for key, (value, _) in racks.items()}, design, words.get("template_sheet"))


def rack_positions_iso(value: Value, frame: str, rack_travel_mm: float | None, where: str) -> tuple[float, ...]:
    """Rack positions typed in ``frame`` ("-40, 0, 40" or one number) as the engine takes
    them (ISO: + to the vehicle's left); DesignError naming ``where`` when one is not a
    number, there is none, or one is beyond the rack travel (checked as typed)."""
    racks = rack_positions(value, where)
    if rack_travel_mm is not None:
        check_racks(racks, float(rack_travel_mm), where)
    return tuple(QUANTITIES["rack_mm"].in_frame(r, "iso", frame) for r in racks)


def template_settings(table: HardpointTable) -> dict[str, Value]:
    """The Input settings Read takes from a template sheet (key -> cell value): the design's
    type and options (what the sheet states, else its type and the axle its name gives;
    blanks for the rest), the sheet's name as ``template_sheet``, and every other setting
    the sheet states. Each value is checked as Input checks it, naming the template's
    cell; a stated key that is not an Input setting is refused."""
    by_key = {s.key: s for s in SETTINGS}
    values: dict[str, Value] = {key: None for key in FROM_TEMPLATE}
    values.update(suspension=table.suspension, axle=table.axle, template_sheet=table.sheet)
    for key, (value, ref) in table.stated.items():
        where = f"{ref} ({key})"
        if key not in by_key:
            raise WorkbookError(f"{where}: {key} is not a setting on Input; remove the row or "
                                "the key")
        values[key] = by_key[key].parse(value, where)
    design_keys({key: (values[key], f"{table.stated[key][1] if key in table.stated else table.sheet} ({key})")
                 for key in DESIGN_KEYS})
    return values
