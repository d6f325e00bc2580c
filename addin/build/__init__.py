"""Building the VBA package: the macro-enabled tool workbook and the ribbon add-in.

``python -m addin.build`` writes ``templates/SuspensionKinematics.xlsm`` and ``.xlam``.

* ``workbook`` - what goes into both files (sheets, VBA modules, buttons, ribbon) and
  the checks that every button and ribbon control names a macro that exists;
* ``xlsm`` - the OOXML package: content types, the VBA part, sheet code names, form
  buttons as VML legacy drawings, the customUI ribbon part;
* ``vbaproject`` - the ``vbaProject.bin`` streams (MS-OVBA); ``ovba`` - MS-OVBA
  compression; ``cfb`` - the compound-file (MS-CFB) writer;
* ``vba/`` - the VBA sources (button macros, ribbon callback, UDF wrappers, ribbon XML).
"""
