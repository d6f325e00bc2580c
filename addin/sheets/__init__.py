"""Sheet layouts and rendering: every sheet the tool writes, as data, and its renderers.

* ``spec`` - renderer-neutral sheet layouts (blocks of cells, formats, charts, buttons);
* ``toolbook`` (Cover, Input), ``runsheet`` (one sheet per run), ``figures`` (the
  figure sheets), ``tables`` (the data tables a sheet's charts are drawn from, and how
  they are found again), ``charts`` (which graphs a sheet shows and where);
* ``render_openpyxl`` - draws a spec headless (openpyxl); the live-Excel renderer is
  ``addin.excel.render``; ``libreoffice`` renders a finished workbook to PDF/PNG.
"""
