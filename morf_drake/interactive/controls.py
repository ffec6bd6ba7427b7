"""Meshcat sliders and buttons as Diagram sources, and the build hook that uses them.

* :class:`MeshcatSliderSource` outputs a slider's value and
  :class:`MeshcatToggleSource` a button's on/off state (each click flips it),
  both sampled in a periodic discrete update every controller period and
  output from state: one Meshcat control becomes one input of any Diagram,
  hand-built or not.
* :class:`MeshcatControls` is what ``morf_drake.build.build_scenario(...,
  controls=...)`` connects instead of a scenario's schedules: a supply
  slider, a φ slider (runs without adaptation), a toggle per CPG-RBF module
  and a :class:`~morf_drake.robots.switched_hold.SwitchedBodyHold` with its
  toggle per blockable body. ``morf_drake.interactive.session`` runs the session.
"""

from __future__ import annotations

from pydrake.geometry import Meshcat
from pydrake.systems.framework import BasicVector, LeafSystem

from morf_drake.layout import NUM_LEGS
from morf_drake.pyleaf import no_witness_lookup
from morf_drake.robots.switched_hold import SwitchedBodyHold
from morf_drake.scenario import BlockWindow, robot_facts
from morf_drake.timing import CONTROL_PERIOD
from morf_drake.validation import check_positive

# Control labels (the names Meshcat shows; tests and scripts use them too).
SUPPLY = "Supply voltage (V)"
PHI = "phi (rad/step)"


def block_label(body: str) -> str:
    """The toggle button that blocks ``body``."""
    return f"Block {body}"


def module_label(module: str) -> str:
    """The toggle button that enables and disables a motor-layer module."""
    return f"Module {module} on/off"


def blockable_bodies(robot_name: str) -> list[str]:
    """The bodies a session offers to block: MORF's feet, a sled leg's foot, the arm."""
    if robot_name == "morf":
        return [f"foot{leg}" for leg in range(NUM_LEGS)]
    if robot_name.startswith("sled"):
        return ["foot"]
    return ["forearm"]


# --------------------------------------------------------------------------- sources


@no_witness_lookup
class MeshcatSliderSource(LeafSystem):
    """Output a Meshcat slider's value, sampled every controller period.

    .. code-block:: text

        ┌─────────────────────┐
        │ MeshcatSliderSource ├────► value (1)
        └─────────────────────┘

    Adds the slider (``Meshcat.AddSlider``) when constructed.

    Ports:
        value (output, 1): the slider's value at the last sample (the slider's
            unit), read from state.

    State:
        discrete (1): the value, set to ``Meshcat.GetSliderValue(name)`` by a
        periodic update every ``period`` s (offset 0); starts at ``value``.
    """

    def __init__(
        self,
        meshcat: Meshcat,
        name: str,
        low: float,
        high: float,
        step: float,
        value: float,
        period: float = CONTROL_PERIOD,
    ):
        super().__init__()
        if not low < high:
            raise ValueError(f"slider {name!r}: low must be < high, got {low}, {high}")
        self.meshcat, self.name = meshcat, name
        actual = meshcat.AddSlider(name, low, high, check_positive("step", step), value)
        self._state = self.DeclareDiscreteState(BasicVector([actual]))
        self.DeclarePeriodicDiscreteUpdateEvent(check_positive("period", period), 0.0, self.Update)
        self.value_output_port = self.DeclareStateOutputPort("value", self._state)

    def Update(self, context, discrete_state):
        discrete_state.get_mutable_vector(self._state).SetAtIndex(
            0, self.meshcat.GetSliderValue(self.name)
        )


@no_witness_lookup
class MeshcatToggleSource(LeafSystem):
    """Output 1 or 0, flipped by each click of a Meshcat button, sampled every controller period.

    .. code-block:: text

        ┌─────────────────────┐
        │ MeshcatToggleSource ├────► on (1)
        └─────────────────────┘

    Adds the button (``Meshcat.AddButton``, which zeroes its click count) when
    constructed.

    Ports:
        on (output, 1): ``initial`` with as many flips as the button has
            clicks at the last sample (1 on, 0 off), read from state.

    State:
        discrete (1): the on/off value, updated every ``period`` s (offset 0)
        from ``Meshcat.GetButtonClicks(name)``.
    """

    def __init__(
        self, meshcat: Meshcat, name: str, initial: bool = False, period: float = CONTROL_PERIOD
    ):
        super().__init__()
        self.meshcat, self.name, self.initial = meshcat, name, bool(initial)
        meshcat.AddButton(name)
        self._state = self.DeclareDiscreteState(BasicVector([float(self.initial)]))
        self.DeclarePeriodicDiscreteUpdateEvent(check_positive("period", period), 0.0, self.Update)
        self.on_output_port = self.DeclareStateOutputPort("on", self._state)

    def Update(self, context, discrete_state):
        on = self.initial ^ bool(self.meshcat.GetButtonClicks(self.name) % 2)
        discrete_state.get_mutable_vector(self._state).SetAtIndex(0, float(on))


# --------------------------------------------------------------------------- build hook


class MeshcatControls:
    """What ``build_scenario(..., controls=...)`` connects instead of a scenario's schedules.

    Each method adds one source to the builder, remembers it (``supply``,
    ``phi``, ``modules[name]``, ``blocks[body]``), and returns the port to
    connect. The slider ranges come from the robot: the servos' supply range
    (:func:`morf_drake.scenario.robot_facts`) and φ from 0.01 to 0.6 rad/step
    (at least 1.5·φ0).
    """

    def __init__(self, meshcat: Meshcat, scenario, period: float = CONTROL_PERIOD):
        self.meshcat, self.scenario, self.period = meshcat, scenario, period
        self.supply: MeshcatSliderSource | None = None
        self.phi: MeshcatSliderSource | None = None
        self.modules: dict[str, MeshcatToggleSource] = {}
        self.blocks: dict[str, tuple[MeshcatToggleSource, object]] = {}

    def supply_voltage_port(self, builder, initial: float):
        """A supply slider (V, the servos' range, 0.1 V steps) starting at ``initial``."""
        low, high = robot_facts(self.scenario.robot.name).supply_range
        self.supply = builder.AddSystem(
            MeshcatSliderSource(self.meshcat, SUPPLY, low, high, 0.1, initial, self.period)
        )
        self.supply.set_name("supply_voltage_slider")
        return self.supply.value_output_port

    def phi_port(self, builder, phi0: float):
        """A φ slider (rad/step, 0.001 steps) starting at ``phi0``."""
        low, high = min(0.01, phi0), max(0.6, 1.5 * phi0)
        self.phi = builder.AddSystem(
            MeshcatSliderSource(self.meshcat, PHI, low, high, 0.001, phi0, self.period)
        )
        self.phi.set_name("phi_slider")
        return self.phi.value_output_port

    def module_enable_port(self, builder, module: str, initial: float):
        """A toggle for ``enable_<module>``, on when ``initial`` ≥ 0.5."""
        src = builder.AddSystem(
            MeshcatToggleSource(self.meshcat, module_label(module), initial >= 0.5, self.period)
        )
        src.set_name(f"enable_{module}_button")
        self.modules[module] = src
        return src.on_output_port

    def block_force_ports(self, builder, robot) -> list:
        """A toggle and a SwitchedBodyHold per blockable body; their spatial-force outputs.

        The stiffness is the scenario's for that body (its ``perturbations.blocks``),
        else the scenario default (``BlockWindow().stiffness``, N/m).
        """
        stiffness = {b.body: b.stiffness for b in self.scenario.perturbations.blocks}
        ports = []
        for body in blockable_bodies(self.scenario.robot.name):
            target, point, _ = robot.block_target(body)
            toggle = builder.AddSystem(
                MeshcatToggleSource(self.meshcat, block_label(body), False, self.period)
            )
            toggle.set_name(f"block_{body}_button")
            hold = SwitchedBodyHold.connect(
                builder,
                robot.plant,
                target,
                point_in_body=point,
                stiffness=stiffness.get(body, BlockWindow().stiffness),
                # The toggle changes at controller ticks only: sample one plant step after.
                switch_period=self.period,
                switch_offset=robot.plant.time_step(),
            )
            hold.set_name(f"block_{body}")
            builder.Connect(toggle.on_output_port, hold.hold_input_port)
            self.blocks[body] = (toggle, hold)
            ports.append(hold.spatial_forces_output_port)
        return ports
