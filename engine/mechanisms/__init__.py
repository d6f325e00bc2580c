"""Suspension types: one module per mechanism, under one solver.

A mechanism module holds everything that depends on the suspension type, and nothing
else does (continuation, sweeps, characteristics and results work on any of them):

* ``NAME``; ``HARDPOINT_NAMES`` (code -> name), ``REQUIRED_CODES``, ``DERIVED_CODES``;
* ``BODIES`` (bodies a point may be given), ``DEFAULT_BODIES`` (code -> body fixed by the
  mechanism); ``KNUCKLE_CODES`` / ``CHASSIS_CODES`` / ``RACK_CODE`` (how the solver
  moves the mechanism's own points);
* ``ROLES``: the codes the characteristics need, by role (``kingpin_lower``,
  ``kingpin_upper``, ``damper_lower``, ``damper_upper``, ``tierod_outer``,
  ``tierod_inner``, ``wheel_centre``);
* ``check_geometry(p)``, ``derive(p)`` (its own derived points, in place) and
  ``move_body_point(design, body, p, R, t)`` for its other bodies;
* ``Mechanism``: a :class:`engine.mechanisms.base.RigidKnuckle` with the type's five
  link equations and their analytic Jacobian. Its ``_setup`` and ``evaluate`` must be
  complex-step safe (engine.sensitivity differentiates through them with complex design
  points): lengths by ``engine.rotation.norm``, arrays in the inputs' dtype.

Adding a suspension type means one new module here and one line in ``MECHANISMS``.
"""
from . import macpherson

MECHANISMS = {macpherson.NAME: macpherson}
DEFAULT = macpherson.NAME


def mechanism(name):
    """The mechanism module of suspension type ``name`` (KeyError if unknown)."""
    return MECHANISMS[name]
