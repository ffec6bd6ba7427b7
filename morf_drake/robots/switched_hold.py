"""A body hold switched on and off by an input instead of a fixed time window.

:class:`~morf_drake.robots.perturbations.BodyHold` holds a body from a start
to an end time fixed when the Diagram is built. :class:`SwitchedBodyHold` is
the same spring–damper hand, but it grips while its ``hold`` input is ≥ 0.5
and lets go when the input drops, so the moment of blocking can come from
anything in the Diagram: a Meshcat button in an interactive session
(``morf_drake.interactive.session``), a sensor, a schedule.
"""

from __future__ import annotations

from morf_drake.robots.perturbations import BodyHold
from morf_drake.validation import check_nonnegative, check_positive

#: Never: the end of the parent's time window (the switch decides instead).
_NEVER = 1.0e9


class SwitchedBodyHold(BodyHold):
    """Hold a point of one body in place while the ``hold`` input is on (≥ 0.5).

    .. code-block:: text

                                 ┌──────────────────┐
        hold ───────────────────►│                  ├────► spatial_forces
        body_poses ─────────────►│ SwitchedBodyHold │
        body_spatial_velocities ►│                  ├────► active (1)
                                 └──────────────────┘

    Every ``switch_period`` s from ``switch_offset`` on (default: every plant
    step) the system samples ``hold``: when it has turned on, the point's position (and the body's
    orientation) becomes the anchor and the spring–damper of
    :class:`~morf_drake.robots.perturbations.BodyHold` acts from the next
    plant step on; when it has turned off, the force stops. Turning it on
    again takes a new anchor where the point is then.

    Ports:
        hold (input, 1): ≥ 0.5 holds, < 0.5 releases (dimensionless).
        body_poses (input, abstract): the plant's ``body_poses`` output.
        body_spatial_velocities (input, abstract): the plant's
            ``body_spatial_velocities`` output.
        spatial_forces (output, abstract list of ExternallyAppliedSpatialForce):
            for the plant's ``applied_spatial_force`` input (empty while released).
        active (output, 1): 1 while holding, else 0.

    A ``hold`` signal that changes only at controller ticks (every 1/60 s)
    needs no faster sampling: ``switch_period=1/60, switch_offset=h`` (h the
    plant step) reacts at the same plant step as sampling every step, with
    one Python event per tick instead of one per plant step.

    State:
        discrete (8): anchor position (3, m), anchor orientation quaternion
        (4, wxyz), holding flag (1), updated by the periodic switch event.

    Parameters (Context):
        stiffness (N/m), damping (N·s/m), rotational_stiffness (N·m/rad),
        rotational_damping (N·m·s/rad), as in ``BodyHold``.
    """

    def __init__(
        self,
        plant,
        body,
        *,
        switch_period: float | None = None,
        switch_offset: float = 0.0,
        **hold_options,
    ):
        """``hold_options``: BodyHold's ``point_in_body``, gains and ``update_period``."""
        super().__init__(plant, body, 0.0, _NEVER, **hold_options)
        period = hold_options.get("update_period") or plant.time_step()
        switch = check_positive(
            "switch_period", period if switch_period is None else switch_period
        )
        switch_offset = check_nonnegative("switch_offset", switch_offset)
        self.hold_input_port = self.DeclareVectorInputPort("hold", 1)
        # The parent's one-shot events call Capture at t = 0 and Release at
        # _NEVER; this periodic event makes Capture the switch.
        self.DeclarePeriodicDiscreteUpdateEvent(switch, switch_offset, self.Capture)

    @classmethod
    def connect(cls, builder, plant, body, **kwargs) -> SwitchedBodyHold:
        """Add a SwitchedBodyHold to ``builder`` with its plant inputs connected.

        ``hold`` and ``spatial_forces`` are left for the caller.
        """
        hold = builder.AddSystem(cls(plant, body, **kwargs))
        builder.Connect(plant.get_body_poses_output_port(), hold.body_poses_input_port)
        builder.Connect(
            plant.get_body_spatial_velocities_output_port(),
            hold.body_spatial_velocities_input_port,
        )
        return hold

    def _holding(self, context) -> bool:
        return context.get_discrete_state(self._state).GetAtIndex(7) > 0.5

    def Capture(self, context, discrete_state):
        """Switch: anchor when ``hold`` turns on, release when it turns off."""
        on = self.hold_input_port.Eval(context)[0] >= 0.5
        if on and not self._holding(context):
            super().Capture(context, discrete_state)
        elif not on:
            self.Release(context, discrete_state)
