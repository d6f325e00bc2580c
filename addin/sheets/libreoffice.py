"""LibreOffice headless: convert workbooks and render a figure sheet to PNG.

Used by the LibreOffice import test and to make docs/figure_vertical.png::

    python -m addin.sheets.libreoffice RESULTS.xlsx "Vertical figure" docs/figure_vertical.png

Needs ``soffice`` (Debian: libreoffice-calc-nogui) and, for PNG, ``pdftoppm`` and
``pdfinfo`` (Debian: poppler-utils). A sheet is rendered as it prints: through its print
areas, landscape, one PNG per page (``render_sheet_pngs``).
"""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

from addin.errors import WorkbookError


def soffice() -> str | None:
    """Path of the LibreOffice binary, or None when it is not installed."""
    return shutil.which("soffice") or shutil.which("libreoffice")


def convert(source: Path, fmt: str, outdir: Path, timeout_s: float = 180) -> Path:
    """``soffice --headless --convert-to fmt`` into ``outdir``; returns the new file.

    A private user profile in ``outdir`` keeps parallel or leftover LibreOffice
    instances from blocking the conversion.
    """
    binary = soffice()
    if binary is None:
        raise WorkbookError("LibreOffice (soffice) is not installed")
    source, outdir = Path(source), Path(outdir)
    profile = (outdir / "lo-profile").resolve().as_uri()
    cmd = [binary, f"-env:UserInstallation={profile}", "--headless", "--norestore",
           "--convert-to", fmt, "--outdir", str(outdir), str(source)]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout_s)
    target = outdir / (source.stem + "." + fmt.split(":")[0])
    if done.returncode != 0 or not target.is_file():
        raise WorkbookError(f"{source}: LibreOffice conversion to {fmt} failed "
                            f"({done.stderr.strip() or done.stdout.strip()})")
    return target


def render_sheet_pngs(workbook: Path, sheet: str, stem: Path, dpi: int = 150) -> list[Path]:
    """PNGs of one sheet of ``workbook`` as LibreOffice prints it, one per page
    (``<stem>-1.png``, ``<stem>-2.png``, ...), each cropped to its content."""
    import openpyxl

    from addin.sheets.render_openpyxl import restore_charts

    if shutil.which("pdftoppm") is None:
        raise WorkbookError("pdftoppm (poppler-utils) is not installed")
    stem = Path(stem)
    out = []
    with tempfile.TemporaryDirectory() as tmp:
        wb = openpyxl.load_workbook(workbook)
        if sheet not in wb.sheetnames:
            raise WorkbookError(f"{workbook}: sheet '{sheet}' not found")
        for name in wb.sheetnames:
            if name != sheet:
                wb.remove(wb[name])
        restore_charts(wb)
        single = Path(tmp) / "sheet.xlsx"
        wb.save(single)
        pdf = convert(single, "pdf", Path(tmp))
        for page in range(1, pdf_pages(pdf) + 1):
            x, y, w, h = _content_box(pdf, Path(tmp), dpi, page)
            part = Path(tmp) / f"page{page}"
            subprocess.run(["pdftoppm", "-png", "-r", str(dpi), "-f", str(page), "-l", str(page),
                            "-x", str(x), "-y", str(y), "-W", str(w), "-H", str(h),
                            "-singlefile", str(pdf), str(part)], check=True, timeout=120)
            target = stem.with_name(f"{stem.name}-{page}.png")
            shutil.move(str(part) + ".png", target)
            out.append(target)
    return out


def render_sheet_png(workbook: Path, sheet: str, png: Path, dpi: int = 150) -> Path:
    """PNG of the first printed page of one sheet of ``workbook``, cropped to its content."""
    png = Path(png)
    pages = render_sheet_pngs(workbook, sheet, png.with_suffix(""), dpi)
    shutil.move(str(pages[0]), png)
    for extra in pages[1:]:
        extra.unlink()
    return png


def pdf_pages(pdf: Path) -> int:
    """Number of pages of ``pdf`` (poppler's pdfinfo)."""
    done = subprocess.run(["pdfinfo", str(pdf)], capture_output=True, text=True, timeout=60, check=True)
    return int(re.search(r"^Pages:\s+(\d+)", done.stdout, re.MULTILINE).group(1))


def _content_box(pdf: Path, tmp: Path, dpi: int, page: int = 1,
                 margin: int = 12) -> tuple[int, int, int, int]:
    """Pixel box (x, y, width, height) at ``dpi`` around everything not white on ``page``.

    Found on a greyscale PGM rendering (a header line, then one byte per pixel).
    """
    stem = tmp / "probe"
    subprocess.run(["pdftoppm", "-gray", "-r", str(dpi), "-f", str(page), "-l", str(page),
                    "-singlefile", str(pdf), str(stem)], check=True, timeout=120)
    data = (tmp / "probe.pgm").read_bytes()
    header = re.match(rb"P5\s+(\d+)\s+(\d+)\s+\d+\s", data)
    width, height = int(header.group(1)), int(header.group(2))
    pixels = data[header.end():]
    rows = [r for r in range(height) if min(pixels[r * width:(r + 1) * width]) < 250]
    cols = [c for c in range(width) if min(pixels[c::width]) < 250]
    if not rows or not cols:
        return 0, 0, width, height
    x0, y0 = max(cols[0] - margin, 0), max(rows[0] - margin, 0)
    x1, y1 = min(cols[-1] + margin, width - 1), min(rows[-1] + margin, height - 1)
    return x0, y0, x1 - x0 + 1, y1 - y0 + 1


if __name__ == "__main__":
    if len(sys.argv) != 4:
        sys.exit("usage: python -m addin.sheets.libreoffice RESULTS.xlsx SHEET OUT.png")
    print(render_sheet_png(Path(sys.argv[1]), sys.argv[2], Path(sys.argv[3])))
