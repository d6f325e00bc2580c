"""Template I/O: the CEVT hardpoint template in (``template``) and back out (``export``).

Both work on the template file itself: ``template`` reads the hardpoint table by its
codes from the sheet XML, ``export`` writes the current hardpoints into the template's
next free columns without touching anything else in the package.
"""
