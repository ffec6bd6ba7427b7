"""Forward model: motor command → expected sensor signal (mechanisms §2.2).

Papers I/II use a gain, ``f(n) = G · c(n)``; Paper V adds the system delay,
``f(n) = G · c(n − d)``, so that the expected and the measured joint angle can
be compared sample by sample (the reference code used d = 5 at 60 Hz).
"""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.primitives import DiscreteTimeDelay, MatrixGain

from morf_drake.timing import CONTROL_PERIOD
from morf_drake.validation import check_array, check_int, check_positive


class ForwardModel(Diagram):
    """Per-channel gain G and an integer delay of d controller steps.

    .. code-block:: text

                    ┌──────────────────────────────────────────┐
        command ───►│ MatrixGain diag(G) ─► DiscreteTimeDelay d ├──► expected
                    └──────────────────────────────────────────┘

    With G = 1 and d ≥ 1 the gain is left out (the delay line alone).

    Ports:
        command (input, ``size``): c(n), e.g. joint targets in rad.
        expected (output, ``size``): f(n) = G ⊙ c(n − d), in the sensor's unit,
            where c(n) is the command present at the update of step n. With
            d = 0 the output is a direct feedthrough of the command; with d ≥ 1
            it is read from the delay line's state (no feedthrough) and is zero
            for the first d steps.

    State:
        d ≥ 1: the delay line of a Drake ``DiscreteTimeDelay`` (d × ``size``),
        updated every ``period`` seconds (default 1/60 s). d = 0: none.

    Parameters:
        gain: G, a scalar (broadcast) or one value per channel (size ``size``).
        delay_steps: d ≥ 0, controller steps (d = 5 ≈ 83 ms at 60 Hz).

    G and d are fixed at construction (built-in systems; change them by
    building a new model). When a plant's sensor reads the state that a
    command reaches one update later, d counts that step too.
    """

    def __init__(
        self,
        gain=1.0,
        delay_steps: int = 0,
        *,
        size: int | None = None,
        period: float = CONTROL_PERIOD,
    ):
        super().__init__()
        delay_steps = check_int("delay_steps", delay_steps, low=0)
        period = check_positive("period", period)
        g = np.atleast_1d(np.asarray(gain, dtype=float))
        if g.ndim != 1:
            raise ValueError(f"gain must be a scalar or a vector, got shape {g.shape}")
        if size is None:
            size = g.size
        size = check_int("size", size, low=1)
        if g.size == 1:
            g = np.full(size, float(g[0]))
        g = check_array("gain", g, (size,))
        self.gain = g.copy()
        self.delay_steps = delay_steps
        self.size = size
        self.period = period

        builder = DiagramBuilder()
        command = expected = None
        if delay_steps == 0 or not np.all(g == 1.0):
            # (With unit gain and a delay, the delay line alone: one system fewer.)
            mg = builder.AddNamedSystem("gain", MatrixGain(np.diag(g)))
            command, expected = mg.get_input_port(), mg.get_output_port()
        if delay_steps > 0:
            # Drake's DiscreteTimeDelay(k) keeps k + 1 samples and outputs the
            # oldest from state: a command c(n) present at the update of step n
            # leaves it at step n + k + 1, hence k = d − 1.
            delay = builder.AddNamedSystem(
                "delay", DiscreteTimeDelay(period, delay_steps - 1, size)
            )
            if expected is None:
                command = delay.get_input_port()
            else:
                builder.Connect(expected, delay.get_input_port())
            expected = delay.get_output_port()
        builder.ExportInput(command, "command")
        builder.ExportOutput(expected, "expected")
        builder.BuildInto(self)
        self.command_input_port = self.GetInputPort("command")
        self.expected_output_port = self.GetOutputPort("expected")
