"""Workbooks around the kinematics engine: CEVT template in, run and figure sheets out.

Rooms, by job:

* ``addin.templateio`` - CEVT template read and lossless export;
* ``addin.sheets`` - sheet layouts (renderer-neutral specs) and the headless renderer
  (``render_openpyxl``, with ``cell_writer`` for saving);
* ``addin.excel`` - the live-Excel edge: button entry points, the xlwings renderer, UDFs;
* ``addin.build`` - building the macro-enabled workbook and add-in (``python -m addin.build``);
* ``addin.actions`` - what each button does, as pure functions of cell values (shared by
  Excel and the headless commands); ``addin.commands`` - those on workbook files;
  ``addin.cli`` - the ``suskin`` command line; ``addin.errors`` - the user-error type.
"""
