"""``python -m addin.build``: write the tool workbook and the add-in into templates/."""
import sys

from addin.build.workbook import main

sys.exit(main())
