"""Sizes on a sheet: how wide a text or a formatted number is, column widths and row
heights that show every cell whole, and chart axes with round units.

Widths are in Excel's column-width unit (the width of one digit of the default font).
Text widths are estimated for the widest common fallback font (DejaVu Sans, which
LibreOffice uses where Calibri is missing); a column wide enough there is wide enough
in Excel's Calibri. A column of width ``w`` shows a text of estimated width ``t`` when
``w >= t + PADDING`` (LibreOffice keeps about two digits of cell margin).
"""

from __future__ import annotations

import math

from addin.sheets.spec import Block, SheetSpec, Value, cell, column_letter, parse_cell
from engine.records import record

PADDING = 2.2
BOLD = 1.12          # bold text is this much wider
KEY_SIZE = 8 / 11    # machine keys (style "key") are 8 pt beside the 11 pt default
LINE_PT = 15.0       # height of one line of 11 pt text, points (Excel's default row)
MAX_HEADER_LINES = 4
INPUT_FONT_SCALE = 12.0 / 11.0   # Excel's Input style is 12 pt, the default font 11 pt
WRAP_WIDTH = 16.0    # a wrapped text makes its column at least this wide
INDENT = 1.5         # width of one indent level

_NARROW = set("ijlI.,:;'|!")
_SLIM = set("frt()[]/-\\ ")
_WIDE = {"m": 1.55, "w": 1.3, "M": 1.36, "W": 1.55, "%": 1.5, "+": 1.32, "=": 1.32,
         "<": 1.32, ">": 1.32, "_": 0.8, "@": 1.6, "&": 1.2}


def text_width(text: str, bold: bool = False) -> float:
    """Estimated width of ``text`` in digit widths."""
    width = 0.0
    for ch in text:
        if ch.isdigit():
            width += 1.0
        elif ch in _NARROW:
            width += 0.47
        elif ch in _SLIM:
            width += 0.62
        elif ch in _WIDE:
            width += _WIDE[ch]
        elif ch.isupper():
            width += 1.12
        else:
            width += 1.0
    return width * (BOLD if bold else 1.0)


def format_number(value: float, fmt: str) -> str:
    """``value`` as Excel shows it in the number format ``fmt`` (the formats we use:
    General, 0, 0.0.., 0.0E+00)."""
    if fmt in ("General", "", None):
        return f"{value:.10g}" if abs(value) >= 1e-4 or value == 0 else f"{value:.5E}"
    if "E+" in fmt:
        mantissa = fmt.split("E")[0]
        decimals = len(mantissa.split(".")[1]) if "." in mantissa else 0
        text = f"{value:.{decimals}E}"
        head, exp = text.split("E")
        return f"{head}E{exp[0]}{abs(int(exp)):02d}"
    decimals = len(fmt.split(".")[1]) if "." in fmt else 0
    text = f"{value:.{decimals}f}"
    return text[1:] if text.startswith("-") and not text.strip("-0.") else text   # no "-0.00"


def display_text(value: Value, fmt: str | None) -> str:
    """What a cell shows."""
    if value is None:
        return ""
    if isinstance(value, bool):
        return "TRUE" if value else "FALSE"
    if isinstance(value, (int, float)):
        return format_number(float(value), fmt or "General")
    return str(value)


def wrap_lines(text: str, width: float, bold: bool = False) -> list[str]:
    """Greedy word wrap of ``text`` into lines that fit a column of ``width``."""
    lines: list[str] = []
    for paragraph in text.split("\n"):
        line = ""
        for word in paragraph.split(" "):
            trial = f"{line} {word}" if line else word
            if line and text_width(trial, bold) + PADDING > width:
                lines.append(line)
                line = word
            else:
                line = trial
        lines.append(line)
    return lines


def width_for(text: str, bold: bool = False) -> float:
    """The column width that shows ``text`` on one line."""
    return math.ceil((text_width(text, bold) + PADDING) * 2) / 2


def number_width(text: str) -> float:
    """The column width a formatted number needs, counting every character as a digit:
    LibreOffice (DejaVu Sans) shows n digits in a column of width n + 1 up to six digits
    and n + 2 beyond (measured), and a number that does not fit shows as ###."""
    return len(text) + (1.0 if len(text) <= 6 else 2.0)


def header_width(text: str, bold: bool = True) -> float:
    """Narrowest width at which ``text`` wraps into at most :data:`MAX_HEADER_LINES` lines."""
    words = max((width_for(w, bold) for w in text.replace("\n", " ").split(" ")), default=0)
    width = max(words, 4.0)
    while len(wrap_lines(text, width, bold)) > MAX_HEADER_LINES:
        width += 0.5
    return width


# --- fitting a sheet ------------------------------------------------------------------

def block_cells(block: Block):
    """(row, col, value) of every non-blank cell of ``block``."""
    row0, col0 = parse_cell(block.anchor)
    for dr, values in enumerate(block.rows):
        for dc, value in enumerate(values):
            if value is not None and value != "":
                yield row0 + dr, col0 + dc, value


def format_ranges(spec: SheetSpec) -> dict[int, list[tuple[int, int, str]]]:
    """column -> (first row, last row, number format) of the spec's formatted ranges, the
    later of two overlapping ranges first (it wins: it was written last)."""
    out: dict[int, list[tuple[int, int, str]]] = {}
    for ref, fmt in reversed(spec.number_formats.items()):
        first, _, last = ref.partition(":")
        r0, c0 = parse_cell(first)
        r1, c1 = parse_cell(last) if last else (r0, c0)
        for c in range(c0, c1 + 1):
            out.setdefault(c, []).append((r0, r1, fmt))
    return out


def format_at(ranges: list[tuple[int, int, str]] | None, row: int) -> str | None:
    """The number format at ``row`` of one column's format_ranges (None: unformatted)."""
    for r0, r1, fmt in ranges or ():
        if r0 <= row <= r1:
            return fmt
    return None


def _fixed_decimals(fmt: str | None) -> bool:
    """True for the formats ``0`` and ``0.0..``: a number's shown width then depends only
    on its count of integer digits and its sign."""
    return fmt is not None and fmt[:1] == "0" and fmt.strip("0.") == "" and fmt.count(".") <= 1


def fit(spec: SheetSpec, minimum: float = 4.0) -> SheetSpec:
    """Give every column holding cells of a fitted block (``Block.fit``) the width its
    widest cell needs, and every row of wrapped cells the height its lines need.

    A header cell wraps into at most :data:`MAX_HEADER_LINES` lines; a ``wrap`` cell
    makes its column as wide as its longest word and wraps into as many lines as it
    needs; any other cell is one line. Widths set in the spec are kept where wider.

    Numbers in a fixed-decimals format (``0``, ``0.00``) are measured once per column and
    format: the shown text of the largest positive and of the most negative value is the
    widest of the column (it has the most integer digits, and the sign where there is one).
    """
    ranges = format_ranges(spec)
    fixed = {fmt: _fixed_decimals(fmt) for fmt in [None, *spec.number_formats.values()]}
    need: dict[int, float] = {}
    headers: list[tuple[int, int, str, bool]] = []
    for block in spec.blocks:
        if not block.fit:
            continue
        bold = block.style in ("header", "heading", "title")
        plain = block.style != "header" and not block.wraps
        extremes: dict[tuple[int, str], list[float]] = {}   # (column, format) -> [largest, smallest]
        row0, col0 = parse_cell(block.anchor)
        for dr, values in enumerate(block.rows):
            r = row0 + dr
            for dc, value in enumerate(values):
                if value is None or value == "":
                    continue
                c = col0 + dc
                fmt = format_at(ranges.get(c), r)
                if plain and type(value) in (float, int) and fixed[fmt] and math.isfinite(value):
                    known = extremes.get((c, fmt))
                    if known is None:
                        extremes[(c, fmt)] = [value, value]
                        need.setdefault(c, minimum)
                    elif value > known[0]:
                        known[0] = value
                    elif value < known[1]:
                        known[1] = value
                    continue
                text = display_text(value, fmt)
                if block.style == "header":
                    need[c] = max(need.get(c, minimum), header_width(text, bold))
                    headers.append((r, c, text, bold))
                elif block.wraps:
                    words = text.replace("\n", " ").split(" ")
                    least = min(width_for(text, bold), WRAP_WIDTH) if isinstance(value, str) else 0
                    need[c] = max([need.get(c, minimum), least] + [width_for(w, bold) for w in words])
                    headers.append((r, c, text, bold))
                elif isinstance(value, (int, float)) and not isinstance(value, bool):
                    need[c] = max(need.get(c, minimum), width_for(text, bold), number_width(text))
                elif block.style == "key":
                    need[c] = max(need.get(c, minimum), text_width(text) * KEY_SIZE + PADDING)
                else:
                    indent = INDENT if block.style == "note" else 0.0
                    scale = INPUT_FONT_SCALE if block.style == "input" else 1.0
                    need[c] = max(need.get(c, minimum), width_for(text, bold) * scale + indent)
        for (c, fmt), values in extremes.items():
            for value in values:
                text = display_text(value, fmt)
                need[c] = max(need[c], width_for(text, bold), number_width(text))
    widths = dict(spec.column_widths)
    for c, w in need.items():
        letter = column_letter(c)
        widths[letter] = max(widths.get(letter, 0.0), w)
    heights = dict(spec.row_heights)
    for r, c, text, bold in headers:
        lines = len(wrap_lines(text, widths[column_letter(c)], bold))
        heights[r] = max(heights.get(r, LINE_PT), lines * LINE_PT)
    spec.column_widths = widths
    spec.row_heights = heights
    return spec


# --- column and row geometry (Excel's rules) --------------------------------------------

def column_pixels(width: float | None, digit_px: int = 7) -> int:
    """Pixels of a column of stored ``width`` (Excel: trunc((256 w + trunc(128/7)) / 256 * 7))."""
    if width is None:
        width = 8.43
    return int(((256 * width + int(128 / digit_px)) / 256) * digit_px)


# --- chart axes ------------------------------------------------------------------------

@record(frozen=True)
class Axis:
    """Limits and major unit of a value axis, and the number format of its labels."""

    lo: float
    hi: float
    major: float
    number_format: str


_ROUND = (1.0, 2.0, 2.5, 5.0)


def _round_units(span: float, fewest: int, most: int) -> list[float]:
    out = []
    k = math.floor(math.log10(span / most)) - 1
    for e in range(k, k + 4):
        for m in _ROUND:
            u = m * 10.0 ** e
            if fewest <= span / u + 1e-9 and span / u <= most + 1e-9:
                out.append(u)
    return sorted(set(out))


def _decimals(x: float, limit: int = 6) -> int:
    for d in range(limit + 1):
        if abs(round(x, d) - x) <= 1e-9 * max(1.0, abs(x)):
            return d
    return limit


def _multiple(x: float, u: float) -> bool:
    q = x / u
    return abs(q - round(q)) < 1e-9 * max(1.0, abs(q))


def _label_format(values: list[float]) -> str:
    if 0 < max(abs(v) for v in values) < 1e-3:
        return "0.0E+00"
    d = max(_decimals(v) for v in values)
    return "0" if d == 0 else "0." + "0" * d


def exact_axis(lo: float, hi: float) -> Axis:
    """An axis from exactly ``lo`` to ``hi`` (the travel or rack range) with a round unit.

    Ticks start at ``lo``. Preferred: a round unit (1, 2, 2.5, 5 x 10^n) that both ends
    are multiples of (ticks on round numbers through 0); else, for a range around 0,
    equal parts of both sides (-T..+T in halves or quarters); else a round unit of
    about eight intervals.
    """
    if hi <= lo:
        hi = lo + 1.0
    span = hi - lo
    units = _round_units(span, 4, 10)
    both = [u for u in units if _multiple(lo, u) and _multiple(hi, u)]
    if both:
        u = min(both, key=lambda u: abs(span / u - 8))
    elif lo < 0 < hi and math.isclose(-lo, hi):
        u = min((hi / n for n in (2, 3, 4, 5)), key=lambda u: (_decimals(u), -hi / u))
    else:
        grain = max((m * 10.0 ** e for e in range(-6, 7) for m in _ROUND if _multiple(lo, m * 10.0 ** e)),
                    default=None)
        u = min(units, key=lambda u: (not _multiple(lo, u),
                                      grain is None or not _multiple(u, grain), abs(span / u - 8)))
    ticks = [lo + i * u for i in range(int(round(span / u)) + 1)]
    return Axis(lo, hi, u, _label_format(ticks))


def fitted_axis(values: list[float | None]) -> Axis | None:
    """An axis that fits ``values`` (never forced to 0): round unit, 4 to 8 intervals,
    limits on multiples of the unit. None when there is no finite value."""
    finite = [v for v in values if v is not None and math.isfinite(v)]
    if not finite:
        return None
    vmin, vmax = min(finite), max(finite)
    span = vmax - vmin
    floor = max(abs(vmax), abs(vmin)) * 1e-3 or 1e-3
    if span < floor:   # a flat line: give it room around its value
        vmin, vmax, span = vmin - floor, vmax + floor, 2 * floor
    best = None
    for u in _round_units(span, 2, 10):
        m0, m1 = math.floor(vmin / u + 1e-9), math.ceil(vmax / u - 1e-9)
        score = (not 4 <= m1 - m0 <= 8, abs(m1 - m0 - 5))
        if best is None or score < best[0]:
            best = (score, m0, m1, u)
    _, m0, m1, u = best
    digits = max(0, -math.floor(math.log10(u)) + 2)
    ticks = [round(m * u, digits) for m in range(m0, m1 + 1)]
    return Axis(ticks[0], ticks[-1], u, _label_format(ticks))


def merge_axes(axes: list[Axis | None]) -> Axis | None:
    """The exact axis covering every axis of ``axes`` (figure sheets: runs of several ranges)."""
    found = [a for a in axes if a is not None]
    if not found:
        return None
    return exact_axis(min(a.lo for a in found), max(a.hi for a in found))


def used_range(spec: SheetSpec) -> str:
    """A1 range from A1 to the last row and column any block writes."""
    last_row, last_col = 1, 1
    for block in spec.blocks:
        for r, c, _ in block_cells(block):
            last_row, last_col = max(last_row, r), max(last_col, c)
    return f"A1:{cell(last_row, last_col)}"
