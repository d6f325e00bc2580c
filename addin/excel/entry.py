"""The Python ends of the tool's buttons: what ``RunPython`` calls from the VBA macros in
``addin/build/vba/SuspensionButtons.bas`` (form buttons of the .xlsm, ribbon of the .xlam).

Each entry point reads the workbook's cells (each sheet once, when first needed), lets
``addin.actions`` decide everything (where every check happens), then draws the resulting sheet specs with
``addin.excel.render``. A user's mistake (``WorkbookError``, ``engine.DesignError``) is
shown in a message box before anything is written; progress goes to the status bar.

Called from the add-in (``.xlam``), the entry points work on the active workbook, not on
the add-in itself; called from the tool workbook, on that workbook.
"""

from __future__ import annotations

from collections.abc import Callable
from datetime import datetime
from functools import partial
from pathlib import Path

import xlwings as xw

import engine
from engine.results import collector_paused
from addin import actions, safe_write
from addin.errors import WorkbookError
from addin.sheets.tables import Grid
from addin.templateio.template import choose_sheet, read_template
from addin.sheets.toolbook import INPUT, read_input
from addin.excel.render import render_all

TITLE = "Suspension Kinematics"
_MSO_COMMENT = 4  # Shape.Type of a cell note: its box is not part of the sheet's used area


def read(path: str) -> None:
    """Read: the hardpoints of the template at ``path`` into Input (its sheet found as
    ``suskin read`` finds it, Input's template_sheet first)."""
    def work(book: xw.Book) -> str:
        cells = _cells(book)
        table = read_template(Path(path), prefer=actions.template_preference(cells))
        render_all(book, actions.read_specs(table, cells, Path(path).name))
        book.sheets[INPUT].activate()
        return f"read {len(table.rows)} hardpoints from {Path(path).name}, sheet '{table.sheet}'"
    _button("Read", work)


def vertical(comment: str = "") -> None:
    """Vertical: solve wheel travel and add the run sheet."""
    _button("Vertical", lambda book: _run(book, "vertical", comment))


def steering(comment: str = "") -> None:
    """Steering: solve rack travel and add the run sheet (refused in a message box for a
    design that is not steered)."""
    _button("Steering", lambda book: _run(book, "steering", comment))


def roll(comment: str = "") -> None:
    """Roll: solve both wheels in roll and add the run sheet."""
    _button("Roll", lambda book: _run(book, "roll", comment))


def map(comment: str = "") -> None:  # noqa: A001 - the button's name, as `suskin map`
    """Map: solve the bump-steer map and add the run sheet."""
    _button("Map", lambda book: _run(book, "map", comment))


def plot() -> None:
    """Plot: redraw the active figure sheet for its flagged runs."""
    def work(book: xw.Book) -> str:
        kind = actions.figure_kind(book.sheets.active.name)
        render_all(book, [actions.plot_spec(kind, _cells(book))])
        return f"plotted the flagged {kind} runs"
    _button("Plot", work)


def delete() -> None:
    """Delete: remove the figures of the active figure sheet."""
    def work(book: xw.Book) -> str:
        kind = actions.figure_kind(book.sheets.active.name)
        render_all(book, [actions.delete_spec(kind, _cells(book))])
        return f"deleted the {kind} figures"
    _button("Delete", work)


def export(path: str, comment: str = "") -> None:
    """Export: Input's hardpoints into the template at ``path``, through Excel."""
    def work(book: xw.Book) -> str:
        cells = _cells(book)
        safe_write.refuse_read_only(Path(path))
        template, opened_here = _open(book.app, Path(path))
        try:
            prefer = actions.export_preference(read_input(cells.grid(INPUT)))
            name = choose_sheet([s.name for s in template.sheets], Path(path), prefer=prefer)
            sheet = template.sheets[name]
            used = max([sheet.used_range.last_cell.column]
                       + [shape.api.BottomRightCell.Column for shape in sheet.shapes
                          if shape.api.Type != _MSO_COMMENT])
            new = actions.export_cells(cells, name, _grid(sheet), used, comment, datetime.now())
            for (row, col), value in new.items():
                sheet.range((row, col)).value = value
            template.save()
        finally:
            if opened_here:
                template.close()
        return f"exported the hardpoints to {Path(path).name}, sheet {name}"
    _button("Export", work)


def sensitivity() -> None:
    """Sensitivity: the Sensitivity sheet for Input's design (the tolerances typed on it kept)."""
    def work(book: xw.Book) -> str:
        book.app.status_bar = f"{TITLE}: computing the sensitivity table ..."
        spec, summary = actions.sensitivity_outcome(_cells(book), datetime.now())
        render_all(book, [spec])
        book.sheets[spec.name].activate()
        return summary
    _button("Sensitivity", work)


def targets(comment: str = "") -> None:
    """Solve targets: the Targets sheet's problem for Input's design onto a new proposal
    sheet; Input is not changed."""
    def work(book: xw.Book) -> str:
        book.app.status_bar = f"{TITLE}: solving the targets ..."
        outcome = actions.targets_outcome(comment, _cells(book), datetime.now())
        render_all(book, outcome.specs)
        book.sheets[outcome.name].activate()
        return outcome.summary
    _button("Solve targets", work)


def apply(name: str = "") -> None:
    """Apply proposal: the proposal sheet ``name``'s hardpoints (blank: the last proposal)
    into Input, only the cells that change."""
    def work(book: xw.Book) -> str:
        sheet, writes, changes = actions.apply_cells(name, _cells(book))
        target = book.sheets[INPUT]
        for (row, col), value in writes.items():
            target.range((row, col)).value = value
        target.activate()
        return f"proposal {sheet} applied to Input: " + ("; ".join(changes) or "nothing to change")
    _button("Apply proposal", work)


# --- the edges ------------------------------------------------------------------------

def _run(book: xw.Book, kind: str, comment: str) -> str:
    book.app.status_bar = f"{TITLE}: solving the {kind} run ..."
    outcome = actions.run_outcome(kind, comment, _cells(book), datetime.now())
    book.app.status_bar = f"{TITLE}: writing {outcome.name} ..."
    render_all(book, outcome.specs)
    book.sheets[outcome.name].activate()
    return outcome.summary


def _target() -> xw.Book:
    """The workbook a button works on: the caller, or the active workbook for the add-in."""
    book = xw.Book.caller()
    if book.name.lower().endswith(".xlam"):
        return book.app.books.active
    return book


def _grid(sheet: xw.Sheet) -> Grid:
    """A sheet's values from A1 to its last used cell, as rows."""
    last = sheet.used_range.last_cell
    return sheet.range((1, 1), (last.row, last.column)).options(ndim=2).value


def _cells(book: xw.Book) -> actions.Cells:
    """The workbook's sheets, each read over COM when the button's logic first asks for
    it (``actions.LazyGrids``): a run reads Input, its figure and its previous run only."""
    return actions.Cells(actions.LazyGrids({sheet.name: partial(_grid, sheet) for sheet in book.sheets}))


def _open(app: xw.App, path: Path) -> tuple[xw.Book, bool]:
    """The workbook at ``path`` in Excel, and whether it was opened here (to close it again)."""
    for book in app.books:
        if Path(book.fullname).resolve() == path.resolve():
            return book, False
    if not path.is_file():
        raise WorkbookError(f"{path}: file not found")
    return app.books.open(str(path)), True


def _button(title: str, work: Callable[[xw.Book], str]) -> None:
    """Run a button's work on its workbook: status bar, screen updates off, and a user's
    mistake in a message box in plain words instead of a traceback."""
    book = _target()
    app = book.app
    app.status_bar = f"{TITLE}: {title} ..."
    app.screen_updating = False
    try:
        with collector_paused():   # as a suskin command (addin.cli.main)
            message = work(book)
    except (WorkbookError, engine.DesignError) as error:
        app.screen_updating = True
        app.status_bar = False
        app.alert(str(error), title=f"{TITLE} - {title}", mode="critical")
        return
    finally:
        app.screen_updating = True
    app.status_bar = f"{TITLE}: {message}"
