"""Suspension types: one module per mechanism, under one solver.

A mechanism module holds everything that depends on the suspension type, and nothing
else does (continuation, sweeps, characteristics and results work on any of them):

* ``NAME``; ``HARDPOINT_NAMES`` (code -> name), ``REQUIRED_CODES``, ``DERIVED_CODES``;
  ``ALIASES`` (descriptive role name -> code, accepted in the design JSON);
* ``OPTION_NAMES`` and ``options(raw)``: the type's own design-JSON options, validated
  with their defaults (double wishbone: ``damper_on``, ``spring_on``);
* ``BODIES`` (bodies a point may be given), ``default_bodies(options)`` (code -> body
  fixed by the mechanism for a design with these options); ``KNUCKLE_CODES`` /
  ``CHASSIS_CODES`` / ``RACK_CODE`` (how the solver moves the mechanism's own points);
  ``ARMS`` (body -> (front pivot, rear pivot, ball joint) of each arm turning about a
  chassis axis, base.arm_point) and ``CARRIED_CODES`` (the type's points whose body,
  the knuckle or an arm, each design chooses);
* ``ROLES``: the codes the characteristics need, by role (``kingpin_lower``,
  ``kingpin_upper``, ``damper_lower``, ``damper_upper``, ``tierod_outer``,
  ``tierod_inner``, ``wheel_centre``; ``spring_lower`` / ``spring_upper`` where the
  spring is not on the damper's axis: then the spring's installation ratio is given);
* ``check_geometry(p)``, ``derive(p)`` (its own derived points, in place) and
  ``move_body_point(design, body, p, R, t)`` for its other bodies;
* ``Mechanism``: a :class:`engine.mechanisms.base.RigidKnuckle` with the type's five
  link equations and their analytic Jacobian. Its ``_setup`` and ``evaluate`` must be
  complex-step safe (engine.sensitivity differentiates through them with complex design
  points): lengths by ``engine.rotation.norm``, arrays in the inputs' dtype.

Adding a suspension type means one new module here and one line in ``MECHANISMS``.
"""
from . import double_wishbone, macpherson

MECHANISMS = {macpherson.NAME: macpherson, double_wishbone.NAME: double_wishbone}
DEFAULT = macpherson.NAME


def types_with(codes):
    """The suspension types (names, in MECHANISMS order) whose required hardpoint codes
    (``REQUIRED_CODES``) are all among ``codes``: the types a set of hardpoints can be."""
    codes = set(codes)
    return [name for name, m in MECHANISMS.items() if set(m.REQUIRED_CODES) <= codes]
