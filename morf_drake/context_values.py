"""A scenario's values that live in a built Diagram's Context, and how to write them.

A study point or a learning roll-out that differs from the scenario a
Diagram was built for only in these values reuses that Diagram
(:class:`morf_drake.runner.RunnerCache`): :func:`structure_key` is the
scenario with them blanked out (two scenarios with one key need the same
Diagram), and :func:`set_context_values` writes *every* one of them from a
scenario into a Context (so a result never depends on which scenario built
the Diagram). Context-settable keys (:data:`CONTEXT_KEYS`), by
``controller.adaptation.mechanism``:

* all: ``duration``, ``description``; ``seed`` (the sensor-noise seed, a
  Context parameter; without noise the seed changes nothing);
  ``perturbations.sensor_noise_variance`` while it stays above 0 (0 removes
  the noise system: a different structure);
* ``none``: ``controller.phi0`` (SO(2) parameter and the logged constant),
  ``controller.alpha``;
* ``dl``, ``dil``: ``controller.phi0``, ``controller.alpha``,
  ``controller.adaptation.bias``, ``.phi_min``, ``.phi_max``, ``.start_delay_steps``;
* ``afdc``: ``controller.phi0`` (initial φ state), ``controller.adaptation.phase_shift``.

Everything else (robot, supply and current schedules, blocks, pattern,
policy, parameter sets, error form, delays, logging) is structure.
"""

from __future__ import annotations

import copy

from pydrake.systems.primitives import ConstantVectorSource

from morf_drake.systems.learners import LearnerParameters

_ALWAYS = ("duration", "description", "seed", "perturbations.sensor_noise_variance")
_SO2 = ("controller.phi0", "controller.alpha")
_LEARNER = (
    "controller.adaptation.bias",
    "controller.adaptation.phi_min",
    "controller.adaptation.phi_max",
    "controller.adaptation.start_delay_steps",
)
#: Keys set in the Context instead of rebuilding, per mechanism (module docstring).
CONTEXT_KEYS = {
    "none": _ALWAYS + _SO2,
    "dl": _ALWAYS + _SO2 + _LEARNER,
    "dil": _ALWAYS + _SO2 + _LEARNER,
    "afdc": _ALWAYS + ("controller.phi0", "controller.adaptation.phase_shift"),
    "hopf": _ALWAYS,
}


#: Mechanism names by the adaptation settings' type (tagged-union schemas).
_MECHANISM_OF_TYPE = {
    "NoAdaptation": "none",
    "DualLearner": "dl",
    "DualIntegralLearner": "dil",
    "Afdc": "afdc",
    "HopfAfo": "hopf",
}


def mechanism(scenario) -> str:
    """The mechanism: ``none``, ``dl``, ``dil``, ``afdc`` or ``hopf``."""
    adapt = scenario.controller.adaptation
    name = getattr(adapt, "mechanism", None)
    if isinstance(name, str):
        return name
    return _MECHANISM_OF_TYPE.get(type(adapt).__name__, type(adapt).__name__)


def learner_bias(scenario) -> float:
    """β the learner uses: the scenario's, else its parameter set's."""
    adapt = scenario.controller.adaptation
    bias = adapt.bias
    # A schema with a ``mechanism`` field marks "the set's own" with −1; one
    # with a tagged union uses None (and honours negative values).
    if bias is None or (hasattr(adapt, "mechanism") and bias < 0):
        return LearnerParameters.resolve(adapt.parameter_set).bias
    return float(bias)


def _set_path(obj, dotted: str, value) -> None:
    *head, last = dotted.split(".")
    for part in head:
        obj = getattr(obj, part, None)
        if obj is None:
            return
    if hasattr(obj, last):
        setattr(obj, last, value)


def structure_key(scenario) -> str:
    """The scenario with its Context-settable values blanked (a deterministic text)."""
    s = copy.deepcopy(scenario)
    noisy = scenario.perturbations.sensor_noise_variance > 0
    for key in CONTEXT_KEYS.get(mechanism(scenario), _ALWAYS):
        _set_path(s, key, "<context>")
    return f"noise={noisy} {s!r}"


def _system(diagram, name: str):
    for s in diagram.GetSystems():
        if s.get_name() == name:
            return s
    return None


def _logged_constant(built, column: str):
    """The ConstantVectorSource feeding the log of ``column`` (NA's φ), if any."""
    sinks = [sink for names, sink in built.logs if names == [column]]
    if not sinks:
        return None
    for (dst, _), (src, _) in built.diagram.connection_map().items():
        if dst is sinks[0] and isinstance(src, ConstantVectorSource):
            return src
    return None


def set_context_values(built, scenario, context) -> None:
    """Write every Context-settable value of ``scenario`` into ``context``."""
    d = built.diagram
    ctrl, adapt = scenario.controller, scenario.controller.adaptation
    mech = mechanism(scenario)
    noise = _system(d, "sensor_noise")
    if noise is not None:
        nctx = noise.GetMyMutableContextFromRoot(context)
        noise.set_variance(nctx, scenario.perturbations.sensor_noise_variance)
        noise.set_seed(nctx, scenario.seed)
    cpg = built.cpg
    cctx = cpg.GetMyMutableContextFromRoot(context)
    if mech in ("none", "dl", "dil"):
        cpg.set_phi(cctx, ctrl.phi0)
        cpg.set_alpha(cctx, ctrl.alpha)
    if mech == "none":
        const = _logged_constant(built, "phi")
        if const is not None:
            const.get_mutable_source_value(
                const.GetMyMutableContextFromRoot(context)
            ).SetFromVector([ctrl.phi0])
    if mech in ("dl", "dil"):
        ad = built.adapter
        actx = ad.GetMyMutableContextFromRoot(context)
        ad.set_bias(actx, learner_bias(scenario))
        # Widen the bounds to hold both φ0s, set φ0, then the point's bounds
        # (which check φ0 against them as a fresh build would).
        lo, hi = ad.get_phi_bounds(actx)
        old = ad.get_phi0(actx)
        ad.set_phi_bounds(
            actx, min(lo, adapt.phi_min, ctrl.phi0, old), max(hi, adapt.phi_max, ctrl.phi0, old)
        )
        ad.set_phi0(actx, ctrl.phi0)
        ad.set_phi_bounds(actx, adapt.phi_min, adapt.phi_max)
        ad.set_start_delay_steps(actx, adapt.start_delay_steps)
    if mech == "afdc":
        cpg.set_phase_shift(cctx, adapt.phase_shift)
        cpg.set_phi(cctx, ctrl.phi0)
