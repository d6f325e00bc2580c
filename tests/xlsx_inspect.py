"""Test helper: what charts a saved .xlsx really contains, read from its zip parts.

Independent of openpyxl (which cannot read charts back): follows workbook.xml ->
sheet -> drawing -> chart parts and counts the series (``<c:ser>``) of each chart.
"""

from __future__ import annotations

import html
import posixpath
import re
import zipfile
from dataclasses import dataclass
from pathlib import Path


@dataclass(frozen=True)
class ChartInfo:
    part: str
    title: str      # the chart's own title (axis titles excluded), paragraphs joined by newlines
    series: int
    refs: tuple[str, ...]  # every <c:f> formula of the chart (ranges, maybe series names)


def _rels(z: zipfile.ZipFile, part: str) -> dict[str, tuple[str, str]]:
    """rId -> (type suffix, absolute target part) of ``part``."""
    folder, name = posixpath.split(part)
    rels_part = posixpath.join(folder, "_rels", name + ".rels")
    if rels_part not in z.namelist():
        return {}
    out = {}
    for tag in re.findall(r"<Relationship\b[^>]*>", z.read(rels_part).decode()):
        rid = re.search(r'Id="([^"]+)"', tag).group(1)
        kind = re.search(r'Type="([^"]+)"', tag).group(1).rsplit("/", 1)[-1]
        target = re.search(r'Target="([^"]+)"', tag).group(1)
        target = target.lstrip("/") if target.startswith("/") else \
            posixpath.normpath(posixpath.join(folder, target))
        out[rid] = (kind, target)
    return out


def charts_by_sheet(path: Path) -> dict[str, list[ChartInfo]]:
    """Sheet name -> its charts, in drawing order."""
    with zipfile.ZipFile(path) as z:
        workbook = z.read("xl/workbook.xml").decode()
        wb_rels = _rels(z, "xl/workbook.xml")
        result = {}
        for tag in re.findall(r"<(?:\w+:)?sheet\b[^>]*>", workbook):
            name = re.search(r'\bname="([^"]*)"', tag).group(1).replace("&amp;", "&")
            rid = re.search(r'\br:id="([^"]*)"', tag).group(1)
            sheet_part = wb_rels[rid][1]
            charts = []
            for kind, drawing in _rels(z, sheet_part).values():
                if kind != "drawing":
                    continue
                for ckind, chart_part in _rels(z, drawing).values():
                    if ckind != "chart":
                        continue
                    xml = z.read(chart_part).decode()
                    head = re.split(r"<(?:c:)?plotArea\b", xml)[0]
                    title = "\n".join(html.unescape("".join(re.findall(r"<a:t>([^<]*)</a:t>", p)))
                                      for p in re.findall(r"<a:p>.*?</a:p>", head, re.S))
                    charts.append(ChartInfo(chart_part, title,
                                            len(re.findall(r"<(?:c:)?ser>", xml)),
                                            tuple(html.unescape(f) for f in re.findall(
                                                r"<(?:c:)?f>([^<]*)</(?:c:)?f>", xml))))
            result[name] = charts
        return result


# --- chart axes, read from the chart XML ------------------------------------------------

_C = "{http://schemas.openxmlformats.org/drawingml/2006/chart}"


@dataclass(frozen=True)
class AxisInfo:
    position: str            # "b" (x) or "l" (y)
    lo: float | None
    hi: float | None
    major: float | None
    gridlines: bool
    crosses_at: float | None


def _val(element, tag):
    found = element.find(tag)
    return None if found is None else float(found.get("val"))


def chart_axes(path: Path) -> dict[str, list[tuple[str, AxisInfo, AxisInfo]]]:
    """Sheet name -> (chart title, x axis, y axis) of each of its charts."""
    import xml.etree.ElementTree as ET
    out = {}
    with zipfile.ZipFile(path) as z:
        for sheet, charts in charts_by_sheet(path).items():
            found = []
            for chart in charts:
                root = ET.fromstring(z.read(chart.part))
                axes = {}
                for ax in root.iter(_C + "valAx"):
                    scaling = ax.find(_C + "scaling")
                    info = AxisInfo(ax.find(_C + "axPos").get("val"), _val(scaling, _C + "min"),
                                    _val(scaling, _C + "max"), _val(ax, _C + "majorUnit"),
                                    ax.find(_C + "majorGridlines") is not None, _val(ax, _C + "crossesAt"))
                    axes[info.position] = info
                found.append((chart.title, axes["b"], axes["l"]))
            out[sheet] = found
    return out


# --- do cells show whole? (an estimate independent of addin.sheets.layout) ------------------

def shown(value, fmt: str) -> str:
    """What a cell shows for ``value`` in the number formats the tool uses."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return "" if value is None else str(value)
    if fmt in (None, "General"):
        return f"{value:.10g}"
    if "E+" in fmt:
        decimals = len(fmt.split("E")[0].partition(".")[2])
        mantissa, exp = f"{value:.{decimals}E}".split("E")
        return f"{mantissa}E{exp[0]}{abs(int(exp)):02d}"
    return f"{value:.{len(fmt.partition('.')[2])}f}"


_NARROW = set("iljI.,:;'|!")
_SLIM = set("frt-()[]/")
_BROAD = set("mwMW%@+=<>")


def text_digits(text: str, bold: bool = False, size: float = 11.0) -> float:
    """Width of ``text`` in digit widths of the 11 pt default font (DejaVu Sans-like
    proportions: digits 1, lower case 0.95, capitals 1.15, narrow and broad letters)."""
    width = 0.0
    for ch in text:
        if ch.isdigit():
            width += 1.0
        elif ch == " ":
            width += 0.5
        elif ch in _NARROW:
            width += 0.45
        elif ch in _SLIM:
            width += 0.65
        elif ch in _BROAD:
            width += 1.5
        else:
            width += 1.15 if ch.isupper() else 0.95
    return width * (1.1 if bold else 1.0) * size / 11.0


def number_room(text: str) -> float:
    """Column width a number needs (LibreOffice, measured: n digits show in a column of
    width n + 1 up to 6 digits, n + 2 beyond)."""
    return len(text) + (1.0 if len(text) <= 6 else 2.0)


def fit_problems(path: Path, sheets: list[str] | None = None) -> list[str]:
    """Cells of ``path`` that cannot show whole: a number wider than its column (it would
    show ###), a text cut by a filled cell to its right, a wrapped text whose words do
    not fit its column or whose lines do not fit its row."""
    import openpyxl
    wb = openpyxl.load_workbook(path)
    problems = []
    for ws in wb.worksheets:
        if sheets is not None and ws.title not in sheets:
            continue
        default = ws.sheet_format.defaultRowHeight or 15
        for row in ws.iter_rows():
            for c in row:
                if c.value is None or c.value == "":
                    continue
                letter = c.column_letter
                width = ws.column_dimensions[letter].width if letter in ws.column_dimensions else 8.43
                room = (width or 8.43) - 1.8
                text = shown(c.value, c.number_format)
                bold = bool(c.font and c.font.b)
                size = float(c.font.sz) if c.font and c.font.sz else 11.0
                where = f"{ws.title}!{c.coordinate} {text!r} (width {width:g})"
                if isinstance(c.value, (int, float)) and not isinstance(c.value, bool):
                    if number_room(text) > (width or 8.43):
                        problems.append(f"{where}: number too wide")
                elif c.alignment is not None and c.alignment.wrap_text:
                    height = ws.row_dimensions[c.row].height or default
                    lines = 0
                    for part in text.split("\n"):
                        line = ""
                        for word in part.split(" "):
                            if text_digits(word, bold, size) > room:
                                problems.append(f"{where}: word {word!r} too wide")
                            trial = f"{line} {word}".strip()
                            if line and text_digits(trial, bold, size) > room:
                                lines, line = lines + 1, word
                            else:
                                line = trial
                        lines += 1
                    if lines * 14.0 > height + 0.5:
                        problems.append(f"{where}: {lines} lines in a row of {height:g} pt")
                else:
                    right = ws.cell(row=c.row, column=c.column + 1).value
                    indent = 1.5 * (c.alignment.indent or 0) if c.alignment else 0
                    if right not in (None, "") and text_digits(text, bold, size) + indent > room:
                        problems.append(f"{where}: text cut by {right!r}")
    return problems
