"""The live-Excel edge (xlwings): kept thin, every decision is made in testable code.

* ``entry`` - what the buttons' ``RunPython`` calls: read the cells, let
  ``addin.actions`` decide, draw the specs;
* ``render`` - draws a sheet spec into the open workbook;
* ``udf`` - the worksheet functions (SK_CHAR, SK_GAIN, SK_SWEEP, SK_SENS).
"""
