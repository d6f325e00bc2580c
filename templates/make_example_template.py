"""Build the example templates: CEVT-style hardpoint workbooks (not CEVT data).

* templates/example_template.xlsx - MacPherson strut, sheet ``HP list Front MacP Current``
  (a SYNTHETIC stand-in for the thesis vehicle, below);
* templates/example_template_front_dw.xlsx - front double wishbone, sheet ``HP list Front
  DW Current``: Project Chrono's generic double wishbone (BSD-3-Clause), from
  templates/front_double_wishbone.json;
* templates/example_template_rear_dw.xlsx - rear double wishbone with a toe link, sheet
  ``HP list Rear DW Current``: SYNTHETIC, from templates/rear_double_wishbone.json.

The vehicle is the thesis stand-in (../shared/reference/thesis_standin.json, copied into
the table below): synthetic hardpoints fitted to the thesis's published results. It is
NOT CEVT data; every place the file shows data says so.

Like a real OEM file it carries a title block with vehicle data, a picture, cell notes,
a formula, defined names and a second sheet, so that what the tool does to templates is
tested on one. The hardpoint table is sheet ``HP list Front MacP Current``, B30:G51
(header row 30, 21 hardpoints; B name, C code, D comment, E X, F Y, G Z; mm, CEVT design
axes X rearward, Y right, Z up; front left wheel, so Y < 0).

The double-wishbone sheets have the same table layout (header row, then B name, C code,
D comment, E X, F Y, G Z; mm, CEVT axes, left wheel) and above it the design's type,
options and settings as rows *label | value | unit | key* (B..E), which Read puts on the
Input sheet (addin.templateio.template). Their hardpoints come from the design JSON
files, so template and JSON are the same design: the front set is turned from ISO into
CEVT axes (x and y change sign) and moved up by a whole number of mm so that z = 0 is the
ground at design (the tyre contact centre; 356 mm); the rear JSON is already CEVT with the
ground at z = 0 (to 0.1 mm: its static camber lifts the contact centre 0.11 mm).

Run:  python templates/make_example_template.py     (rewrites the .xlsx files; deterministic)
The pictures are drawn here without any imaging library (a minimal PNG writer).
"""

from __future__ import annotations

import io
import json
import struct
import zlib
from datetime import datetime
from pathlib import Path

import xlsxwriter

HERE = Path(__file__).resolve().parent
OUTPUT = HERE / "example_template.xlsx"
SHEET = "HP list Front MacP Current"
STANDIN_NOTE = "SYNTHETIC STAND-IN for the thesis vehicle - not CEVT data"
#: double wishbone examples: axle -> (template file, sheet, design JSON)
DW_EXAMPLES = {"front": (HERE / "example_template_front_dw.xlsx", "HP list Front DW Current",
                         HERE / "front_double_wishbone.json"),
               "rear": (HERE / "example_template_rear_dw.xlsx", "HP list Rear DW Current",
                        HERE / "rear_double_wishbone.json")}

# Thesis stand-in (thesis_standin.json), CEVT axes, mm.
STRUT_BOTTOM = (28.0, -620.8, 450.4)   # hp44
TOP_MOUNT = (61.7, -577.1, 865.2)      # hp7


def _on_strut_axis(fraction: float) -> tuple[float, float, float]:
    """Point on the strut axis hp44 -> hp7 at ``fraction`` (1 = hp7), rounded to 0.1 mm."""
    return tuple(round(b + fraction * (t - b), 1) for b, t in zip(STRUT_BOTTOM, TOP_MOUNT))


# (name, code, comment, (X, Y, Z)) in table order, rows 31..51. The engine's points are
# the thesis stand-in; the others are invented but plausible for this car.
HARDPOINTS = [
    ("Lower arm front bush", "hp3", "chassis, subframe", (8.4, -357.4, 211.3)),
    ("Lower arm rear bush", "hp4", "chassis, subframe", (332.8, -395.4, 220.8)),
    ("Lower ball joint", "hp6", "knuckle / lower arm", (-5.4, -754.9, 177.6)),
    ("Strut top mount", "hp7", "chassis, body tower", TOP_MOUNT),
    ("Wheel centre", "hp9", "knuckle", (0.0, -780.0, 331.8)),
    ("Spring seat lower", "hp10", "strut", _on_strut_axis(0.45)),
    ("Spring seat upper", "hp11", "chassis, top mount", _on_strut_axis(0.9)),
    ("Tie rod outer", "hp12", "knuckle", (149.7, -713.4, 254.4)),
    ("Tie rod inner", "hp14", "rack", (160.2, -365.0, 271.5)),
    ("Strut aligning point", "hp36", "on strut axis above hp7", _on_strut_axis(1.08)),
    ("Anti-roll bar drop link lower", "hp15", "strut bracket", (58.5, -655.0, 560.0)),
    ("Anti-roll bar drop link upper", "hp16", "anti-roll bar end", (95.0, -640.0, 330.0)),
    ("Anti-roll bar bush", "hp17", "chassis, subframe", (180.0, -420.0, 300.0)),
    ("Damper bottom", "hp44", "strut axis point on knuckle", STRUT_BOTTOM),
    ("Subframe mount front", "hp22", "body", (-120.0, -430.0, 230.0)),
    ("Subframe mount rear", "hp23", "body", (520.0, -410.0, 215.0)),
    ("Steering rack mount", "hp24", "subframe", (185.0, -300.0, 265.0)),
    ("Brake caliper mount upper", "hp25", "knuckle", (95.0, -690.0, 420.0)),
    ("Brake caliper mount lower", "hp26", "knuckle", (120.0, -700.0, 260.0)),
    ("Jounce bumper contact", "hp27", "strut", _on_strut_axis(0.78)),
    ("Drive shaft inner joint", "hp28", "gearbox", (20.0, -210.0, 320.0)),
]

VEHICLE_DATA = [
    ("Project", "Example car (synthetic stand-in)", ""),
    ("Wheelbase", 2730, "mm"),
    ("Tyre loaded radius", 331.8, "mm"),
    ("Front track (wheel centres)", None, "mm"),   # formula, see below
    ("Static camber", -0.9, "deg"),
    ("Static toe (+ toe-in)", 0.04, "deg"),
    ("Rack travel, centre to end", 82.6, "mm"),
    ("Wheel travel bump", 80, "mm"),
    ("Wheel travel rebound", -110, "mm"),
]


# --- minimal PNG writer -------------------------------------------------------------

def _png(width: int, height: int, pixels: bytearray) -> bytes:
    """An RGB 8-bit PNG from ``pixels`` (width*height*3 bytes, rows top to bottom)."""
    def chunk(kind: bytes, data: bytes) -> bytes:
        return (struct.pack(">I", len(data)) + kind + data
                + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF))
    raw = b"".join(b"\x00" + bytes(pixels[y * width * 3:(y + 1) * width * 3])
                   for y in range(height))
    header = struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header)
            + chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b""))


GREY, BLUE, RED, GREEN, BLACK = (150, 150, 150), (30, 70, 160), (200, 40, 40), (40, 140, 60), (0, 0, 0)


def schematic_png() -> bytes:
    """Y-Z view from behind of the stand-in's hardpoints: wheel, arm, strut, tie rod."""
    p = {code: (xyz[1], xyz[2]) for _, code, _, xyz in HARDPOINTS}
    links = [("hp3", "hp6", BLUE, 2), ("hp6", "hp9", BLUE, 1), ("hp9", "hp44", BLUE, 1),   # arm, knuckle
             ("hp44", "hp7", RED, 3), ("hp14", "hp12", BLUE, 1)]                           # strut, tie rod
    return front_view_png(p, links, ("hp3", "hp4", "hp6", "hp7", "hp9", "hp12", "hp14", "hp44"),
                          331.8, -900.0, -250.0)


def front_view_png(p: dict, links: list, dots: tuple, radius: float, y0: float, ground_to: float) -> bytes:
    """Y-Z view from behind (CEVT y, z in mm; y0: the picture's left edge): the ground up
    to y ``ground_to``, the tyre outline (225 mm wide, 2 x ``radius`` high) at hp9, the
    ``links`` (code, code, colour, half width in px) and a dot on every code of ``dots``."""
    width, height, scale = 300, 320, 0.33
    z0 = -30.0
    pixels = bytearray(b"\xff" * (width * height * 3))

    def to_px(y: float, z: float) -> tuple[int, int]:
        return int((y - y0) * scale) + 10, height - 1 - int((z - z0) * scale)

    def dot(px: int, py: int, colour: tuple[int, int, int], r: int = 1) -> None:
        for dx in range(-r, r + 1):
            for dy in range(-r, r + 1):
                x, y = px + dx, py + dy
                if 0 <= x < width and 0 <= y < height:
                    pixels[(y * width + x) * 3:(y * width + x) * 3 + 3] = bytes(colour)

    def line(a, b, colour, r=1) -> None:
        (ax, ay), (bx, by) = to_px(*a), to_px(*b)
        n = max(abs(bx - ax), abs(by - ay), 1)
        for i in range(n + 1):
            dot(round(ax + (bx - ax) * i / n), round(ay + (by - ay) * i / n), colour, r)

    line((y0, 0), (ground_to, 0), GREY)                        # ground
    wy, r = p["hp9"][0], radius                                # tyre outline, 225 mm wide
    for a, b in [((wy - 112, 0), (wy + 112, 0)), ((wy + 112, 0), (wy + 112, 2 * r)),
                 ((wy + 112, 2 * r), (wy - 112, 2 * r)), ((wy - 112, 2 * r), (wy - 112, 0))]:
        line(a, b, BLACK)
    for a, b, colour, half in links:
        line(p[a], p[b], colour, half)
    for code in dots:
        dot(*to_px(*p[code]), BLACK, 3)
    return _png(width, height, pixels)


# --- workbook -----------------------------------------------------------------------

def _workbook(path: Path, sheet: str, subject: str, comments: str):
    """A new xlsxwriter workbook with its document properties and the formats (title,
    warning, heading, header, coord) every example template uses."""
    wb = xlsxwriter.Workbook(str(path))
    wb.set_properties({
        "title": f"{sheet} - example template",
        "subject": subject,
        "author": "suspension-kinematics project",
        "comments": comments,
        "created": datetime(2026, 1, 1, 12, 0, 0),
    })
    formats = [wb.add_format({"bold": True, "font_size": 14}),
               wb.add_format({"bold": True, "font_color": "#C00000"}),
               wb.add_format({"bold": True, "font_size": 11}),
               wb.add_format({"bold": True, "bg_color": "#D9E1F2", "bottom": 1}),
               wb.add_format({"num_format": "0.0"})]
    return wb, formats


def build(path: Path = OUTPUT) -> Path:
    """Write the example template to ``path`` (same bytes on every run)."""
    wb, (title, warning, heading, header, coord) = _workbook(
        path, SHEET, STANDIN_NOTE, "Hardpoints are synthetic (fitted to the thesis's published results).")

    ws = wb.add_worksheet(SHEET)
    ws.set_landscape()
    ws.fit_to_pages(1, 0)   # one page wide when printed
    ws.set_column("A:A", 2)
    ws.set_column("B:B", 30)
    ws.set_column("C:C", 12)
    ws.set_column("D:D", 26)
    ws.set_column("E:G", 10)
    ws.write("B2", "Hardpoint list - Front MacPherson - Current", title)
    ws.write("B3", STANDIN_NOTE, warning)
    ws.write("B5", "Vehicle data", heading)
    for i, (label, value, unit) in enumerate(VEHICLE_DATA):
        row = 5 + i  # 0-based: Excel rows 6..14
        ws.write(row, 1, label)
        if value is not None:
            ws.write(row, 2, value)
        ws.write(row, 3, unit)
    wheel_centre_row = 31 + [c for _, c, _, _ in HARDPOINTS].index("hp9")
    ws.write_formula("C9", f"=2*ABS(F{wheel_centre_row})", None, 1560.0)
    ws.write_comment("C9", "Formula: twice the wheel-centre Y (hp9) of the table below.")
    ws.write("B16", "Coordinate system", heading)
    ws.write("B17", "CEVT design axes: X rearward, Y right, Z up; mm")
    ws.write("B18", "Origin: front axle line, vehicle centre plane, ground at design")
    ws.write("B19", "Side: front left wheel (Y < 0)")
    ws.write("B21", "Revision", heading)
    ws.write("B22", "R03 - example for the suspension-kinematics tool")
    ws.write("B23", "Responsible: wheel suspension (example)")
    ws.write("B25", "Picture: the hardpoints in Y-Z, seen from behind (schematic)")
    ws.insert_image("I2", "front_view.png",
                    {"image_data": io.BytesIO(schematic_png()), "x_scale": 1, "y_scale": 1})

    ws.write("B29", "Hardpoints, design position [mm], CEVT axes", heading)
    for col, text in enumerate(["Name", "Code", "Comment", "X", "Y", "Z"], start=1):
        ws.write(29, col, text, header)
    for i, (name, code, comment, xyz) in enumerate(HARDPOINTS):
        row = 30 + i  # 0-based: Excel rows 31..51
        ws.write(row, 1, name)
        ws.write(row, 2, code)
        ws.write(row, 3, comment)
        for j, v in enumerate(xyz):
            ws.write_number(row, 4 + j, v, coord)
    top_mount_row = 31 + [c for _, c, _, _ in HARDPOINTS].index("hp7")
    ws.write_comment(f"C{top_mount_row}",
                     "hp7: centre of the top-mount rubber, on the strut axis. "
                     "Synthetic stand-in value, not CEVT data.")
    wb.define_name("HardpointTable", f"='{SHEET}'!$B$30:$G$51")
    wb.define_name("Wheelbase", f"='{SHEET}'!$C$7")

    history = wb.add_worksheet("Revision history")
    history.set_column("A:A", 8)
    history.set_column("B:B", 14)
    history.set_column("C:C", 60)
    for r, row in enumerate([
        ("Rev", "Date", "Change"),
        ("R01", "2025-09-01", "First issue (synthetic example)"),
        ("R02", "2025-11-15", "Tie rod outer moved 2 mm rearward (synthetic example)"),
        ("R03", "2026-01-01", "Anti-roll bar drop link updated (synthetic example)"),
    ]):
        history.write_row(r, 0, row, header if r == 0 else None)
    wb.close()
    return path


# --- double wishbone ------------------------------------------------------------------

#: rows of the double-wishbone table: code, comment (the body it is on; the carried
#: points' comment is completed from the design's damper_on / spring_on)
DW_ROWS = [("hp3", "chassis"), ("hp4", "chassis"), ("hp6", "knuckle / lower wishbone"),
           ("hp53", "chassis"), ("hp54", "chassis"), ("hp56", "knuckle / upper wishbone"),
           ("hp9", "knuckle"), ("hp12", "knuckle"), ("hp14", None),
           ("hp60", "spring_on"), ("hp61", "chassis"), ("hp94", "damper_on"), ("hp57", "chassis")]
ON_BODY = {"lower": "lower wishbone", "upper": "upper wishbone", "knuckle": "knuckle"}
DW_TEXT = {
    "front": ("Hardpoint list - Front double wishbone - Current",
              "Hardpoints: Project Chrono's generic double wishbone (BSD-3-Clause) - not CEVT data; "
              "the vehicle data are synthetic",
              ["Source: Project Chrono, data/vehicle/generic/suspension/DoubleWishbone.json, Copyright (c) "
               "Project Chrono developers (projectchrono.org),",
               "BSD-3-Clause licence (redistribution with this notice; provided as is, without warranty). "
               "Converted: m -> mm, ISO -> CEVT axes,",
               "Z moved up {dz:g} mm so that z = 0 is the ground at design. Chrono names: LCA_F/B/U = hp3/hp4/hp6, "
               "UCA_F/B/U = hp53/hp54/hp56, SPINDLE = hp9,",
               "TIEROD_U/C = hp12/hp14, SPRING_A/C = hp60/hp61, SHOCK_A/C = hp94/hp57. Chrono publishes no "
               "reference curves for this design."],
              "Origin: front axle line, vehicle centre plane, ground at design"),
    "rear": ("Hardpoint list - Rear double wishbone - Current",
             "SYNTHETIC example rear axle (toe link) - not CEVT data, not a real car",
             ["Invented but plausible hardpoints (about 14 % anti-squat with rear drive, 114 mm roll "
              "centre); the toe link's inner point hp14 is on the body."],
             "Origin: front axle line (the rear axle is at X = 2800), vehicle centre plane, ground at design"),
}
#: the vehicle-data rows' labels and units: those of the Input sheet's settings
DATA_LABELS = {
    "suspension": ("Suspension type", "-"), "axle": ("Axle", "-"),
    "steered": ("Steered (tie rod on a rack)", "-"), "damper_on": ("Damper lower end on", "-"),
    "spring_on": ("Spring lower end on", "-"), "bump_mm": ("Bump travel", "mm"),
    "rebound_mm": ("Rebound travel", "mm"), "steps": ("Steps", "-"), "rack_travel_mm": ("Rack travel", "mm"),
    "tyre_loaded_radius_mm": ("Tyre loaded radius", "mm"), "wheelbase_mm": ("Wheelbase", "mm"),
    "static_camber_deg": ("Static camber angle", "deg"), "static_toe_deg": ("Static toe angle (+ toe-in)", "deg"),
    "cog_height_mm": ("CoG height", "mm"), "brake_front_fraction": ("Brake force on front axle", "-"),
    "drive_front_fraction": ("Drive force on front axle", "-"),
}
DATA_ROW, TABLE_ROW = 10, 36          # header rows (1-based) of the vehicle data and the hardpoints


def dw_design(axle: str) -> tuple[dict, dict[str, tuple[float, float, float]], float]:
    """(design JSON, code -> CEVT point with the ground at z = 0, the z shift) of an example."""
    from engine import load_design
    from engine.frames import from_iso

    raw = json.loads(DW_EXAMPLES[axle][2].read_text(encoding="utf-8"))
    design = load_design(raw)
    dz = float(round(-float(from_iso(design.points_iso["hp21"], "cevt")[2])))   # whole mm
    points = {}
    for code, xyz in design.points_iso.items():
        if code in dict(DW_ROWS):
            x, y, z = (round(float(v), 1) + 0.0 for v in from_iso(xyz, "cevt"))
            points[code] = (x, y, round(z + dz, 1) + 0.0)
    return raw, points, dz


def build_double_wishbone(axle: str, path: Path | None = None) -> Path:
    """Write the front or rear double-wishbone example template (same bytes on every run)."""
    from engine import load_design
    from engine.mechanisms.double_wishbone import HARDPOINT_NAMES

    default_path, sheet, _ = DW_EXAMPLES[axle]
    path = path or default_path
    raw, points, dz = dw_design(axle)
    design = load_design(raw)
    title_text, note, source, origin = DW_TEXT[axle]
    wb, (title, warning, heading, header, coord) = _workbook(
        path, sheet, note, "Double-wishbone example for the suspension-kinematics tool; not CEVT data.")
    key = wb.add_format({"font_color": "#808080", "font_size": 8})

    ws = wb.add_worksheet(sheet)
    ws.set_landscape()
    ws.fit_to_pages(1, 0)
    ws.set_column("A:A", 2)
    ws.set_column("B:B", 34)
    ws.set_column("C:C", 16)
    ws.set_column("D:D", 26)
    ws.set_column("E:G", 10)
    ws.write("B2", title_text, title)
    ws.write("B3", note, warning)
    for i, line in enumerate(source):
        ws.write(3 + i, 1, line.format(dz=dz))
    ws.write(DATA_ROW - 2, 1, "Vehicle and suspension data (read by the tool by the key in column E)", heading)
    for col, text in enumerate(["Item", "Value", "Unit", "Key"], start=1):
        ws.write(DATA_ROW - 1, col, text, header)
    data = {"suspension": design.suspension, "axle": design.axle, "steered": "yes" if design.steered else "no",
            **design.options, **raw["settings"]}
    for i, (name, value) in enumerate(data.items()):
        label, unit = DATA_LABELS[name]
        ws.write(DATA_ROW + i, 1, label)
        ws.write(DATA_ROW + i, 2, value)
        ws.write(DATA_ROW + i, 3, unit)
        ws.write(DATA_ROW + i, 4, name, key)
    codes = [code for code, _ in DW_ROWS]
    track_row = DATA_ROW + len(data)
    hp9_row = TABLE_ROW + 1 + codes.index("hp9")
    ws.write(track_row, 1, "Track (wheel centres)")
    ws.write_formula(track_row, 2, f"=2*ABS(F{hp9_row})", None, 2 * abs(points["hp9"][1]))
    ws.write(track_row, 3, "mm")
    ws.write_comment(track_row, 2, "Formula: twice the wheel-centre Y (hp9) of the table below; no key, "
                                   "so the tool does not read it.")
    notes_row = track_row + 2
    for i, line in enumerate(["CEVT design axes: X rearward, Y right, Z up; mm", origin,
                              f"Side: {axle} left wheel (Y < 0)"]):
        ws.write(notes_row + i, 1, line, heading if i == 0 else None)
    ws.write(TABLE_ROW - 3, 1, "Picture: the hardpoints in Y-Z, seen from behind (schematic)")
    p = {code: (xyz[1], xyz[2]) for code, xyz in points.items()}
    links = [("hp3", "hp6", BLUE, 2), ("hp4", "hp6", BLUE, 1), ("hp53", "hp56", BLUE, 2),
             ("hp54", "hp56", BLUE, 1), ("hp6", "hp56", BLUE, 1), ("hp6", "hp9", BLUE, 1),
             ("hp14", "hp12", BLUE, 1), ("hp94", "hp57", RED, 3), ("hp60", "hp61", GREEN, 1)]
    y0 = 100.0 * ((min(v[0] for v in p.values()) - 140) // 100)
    picture = front_view_png(p, links, tuple(codes), design.settings.tyre_loaded_radius_mm, y0, -200.0)
    ws.insert_image("I2", "front_view.png", {"image_data": io.BytesIO(picture), "x_scale": 1, "y_scale": 1})

    ws.write(TABLE_ROW - 2, 1, "Hardpoints, design position [mm], CEVT axes", heading)
    for col, text in enumerate(["Name", "Code", "Comment", "X", "Y", "Z"], start=1):
        ws.write(TABLE_ROW - 1, col, text, header)
    on = {"damper_on": ON_BODY[design.options["damper_on"]], "spring_on": ON_BODY[design.options["spring_on"]]}
    for i, (code, comment) in enumerate(DW_ROWS):
        row = TABLE_ROW + i
        if comment is None:
            comment = "rack" if design.steered else "chassis (toe link inner point)"
        name = HARDPOINT_NAMES[code].split(" (")[0]       # "tie rod outer (toe link outer)"
        if not design.steered:
            name = name.replace("tie rod", "toe link")
        ws.write(row, 1, name[:1].upper() + name[1:])
        ws.write(row, 2, code)
        ws.write(row, 3, on.get(comment, comment))
        for j, v in enumerate(points[code]):
            ws.write_number(row, 4 + j, v, coord)
    ws.write_comment(TABLE_ROW + codes.index("hp56"), 2,
                     "hp56: upper ball joint, on the knuckle (the upper wishbone's outer point). "
                     "Double-wishbone codes hp53/hp54/hp56, hp57, hp60/hp61, hp94 are the tool's, "
                     "not CEVT's.")
    wb.define_name("HardpointTable", f"='{sheet}'!$B${TABLE_ROW}:$G${TABLE_ROW + len(DW_ROWS)}")
    wb.close()
    return path


if __name__ == "__main__":
    print(build())
    for axle in DW_EXAMPLES:
        print(build_double_wishbone(axle))
