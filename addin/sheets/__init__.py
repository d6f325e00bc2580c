"""Sheet layouts and rendering: every sheet the tool writes, as data, and its renderers.

* ``spec`` - renderer-neutral sheet layouts (blocks of cells, formats, charts, buttons);
* ``toolbook`` (Cover, Input), ``runsheet`` (one sheet per run), ``figures`` (the
  figure sheets), ``sensitivity`` (the Sensitivity sheet), ``targets`` (the Targets
  sheet), ``proposal`` (a proposal sheet of Solve targets);
* what they are drawn from: ``kinds`` (every quantity's label, unit, sign and format;
  every run kind's axes, graphs and design values), ``steps`` (an analysis' result as
  one table of steps), ``suspension`` (a design's type in the sheets' words), ``tables``
  (the data tables a sheet's charts are drawn from, and how they are found again),
  ``charts`` (which graphs a sheet shows and where), ``layout`` (column widths, row
  heights, round chart axes);
* ``render_openpyxl`` - draws a spec headless (openpyxl); the live-Excel renderer is
  ``addin.excel.render``; ``libreoffice`` renders a finished workbook to PDF/PNG.
"""
