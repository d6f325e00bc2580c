"""The suspension type of a design in the words the sheets use, and its CEVT sheet name.

A design's type is the engine's (``engine.mechanisms``: ``"macpherson"``,
``"double_wishbone"``) with its axle (``"front"`` | ``"rear"``). The sheets name it

* in the CEVT template sheet's style: ``"HP list Front MacP Current"``,
  ``"HP list Front DW Current"``, ``"HP list Rear DW Current"`` (:func:`template_sheet`);
* as a short tag, ``"MacP front"``, ``"DW rear"`` (:func:`tag`), written in the metadata row
  of every per-step table so a figure sheet's copy of a run still says what it was;
* in words, ``"double wishbone, rear axle"`` (:func:`words`), and with the design's options
  on a run sheet: ``"double wishbone, rear axle (toe link); damper lower end on the
  knuckle, spring lower end on the lower wishbone"`` (:func:`describe`).
"""

from __future__ import annotations

from engine.design import AXLES
from engine.mechanisms import DEFAULT, MECHANISMS

#: CEVT-style abbreviation of each type, as in the template sheet names.
SHORT = {"macpherson": "MacP", "double_wishbone": "DW"}
#: The type in words.
NAMES = {"macpherson": "MacPherson strut", "double_wishbone": "double wishbone"}
#: The body a damper / spring end is on (engine option value -> words).
ON_WORDS = {"lower": "the lower wishbone", "upper": "the upper wishbone", "knuckle": "the knuckle"}


def short(suspension: str) -> str:
    return SHORT.get(suspension, suspension)


def name(suspension: str) -> str:
    return NAMES.get(suspension, suspension.replace("_", " "))


def template_sheet(suspension: str, axle: str) -> str:
    """The CEVT-style hardpoint sheet of a type and axle: "HP list Rear DW Current"."""
    return f"HP list {axle.capitalize()} {short(suspension)} Current"


def tag(suspension: str, axle: str) -> str:
    """"DW rear": the short tag of a type and axle."""
    return f"{short(suspension)} {axle}"


def parse_tag(text: object) -> tuple[str, str] | None:
    """(suspension, axle) of a tag written by :func:`tag`, None for any other text."""
    if not isinstance(text, str):
        return None
    for suspension in MECHANISMS:
        for axle in AXLES:
            if text.strip() == tag(suspension, axle):
                return suspension, axle
    return None


def words(suspension: str, axle: str) -> str:
    """"double wishbone, rear axle"."""
    return f"{name(suspension)}, {axle} axle"


def words_of_tag(text: object) -> str:
    """The words of a tag; a table written before tags existed is a MacPherson front axle."""
    found = parse_tag(text) or (DEFAULT, "front")
    return words(*found)


def describe(design) -> str:
    """The design's type in words with its steering and the type's options, for a run sheet.

    ``design``: an ``engine.Design``."""
    link = "tie rod on the rack" if design.steered else "toe link fixed to the body"
    text = f"{words(design.suspension, design.axle)} ({link})"
    options = design.options
    if "damper_on" in options:
        damper, spring = options["damper_on"], options.get("spring_on", options["damper_on"])
        if damper == spring:
            text += f"; damper and spring lower ends on {ON_WORDS.get(damper, damper)}"
        else:
            text += (f"; damper lower end on {ON_WORDS.get(damper, damper)}, spring lower end on "
                     f"{ON_WORDS.get(spring, spring)}")
    return text
