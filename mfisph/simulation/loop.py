"""The time loop: a model, a stop time and callbacks on schedules (after Oceananigans'
``Simulation``).

The :class:`~mfisph.simulation.model.Model` only knows how to advance by dt. A
:class:`Simulation` advances it to ``stop_time``, landing a step exactly on every time a
callback's schedule names, and after each step calls, in order, every callback whose schedule
is due. Writers, checkpoints, progress and divergence checks are all callbacks:

    Callback(check, IterationInterval(1))
    Callback(write_frame, SimulatedTimes(output_times))
    Callback(save_checkpoint, WallTimeInterval(5.0))

A schedule is an object with ``due(sim) -> bool`` and ``next_time(t) -> float`` (the next
simulated time the loop must land on, ``inf`` if none). A resumed run passes where a counting
schedule stood (``SimulatedTimes(times, start=...)``).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from mfisph.ppe.pressure import PressureSolveError
from mfisph.simulation.losses import Divergence

LANDING_TOL = 1e-9
"""Two simulated times closer than this (s) are the same time."""


class IterationInterval:
    """Due every ``n`` steps."""

    def __init__(self, n: int = 1):
        self.n = max(int(n), 1)

    def due(self, sim) -> bool:
        return sim.step % self.n == 0

    def next_time(self, t) -> float:
        return math.inf


class SimulatedTimes:
    """Due at each of ``times`` (s, sorted); the loop lands a step exactly on each."""

    def __init__(self, times, start: int = 0):
        self.times = np.asarray(times, dtype=float)
        self.index = start

    def next_time(self, t) -> float:
        return float(self.times[self.index]) if self.index < len(self.times) else math.inf

    def due(self, sim) -> bool:
        if self.index < len(self.times) and abs(sim.t - self.times[self.index]) <= LANDING_TOL:
            self.index += 1
            return True
        return False


class WallTimeInterval:
    """Due once ``seconds`` of wall time have passed since it was last due (and ``also(sim)``
    holds, when given: checkpoints wait for a step whose next PPE solve rebuilds its AMG
    hierarchy, so that a resumed run repeats the uninterrupted one bitwise)."""

    def __init__(self, seconds: float, also=None):
        self.seconds = seconds
        self.also = also
        self.last = time.perf_counter()

    def next_time(self, t) -> float:
        return math.inf

    def due(self, sim) -> bool:
        now = time.perf_counter()
        if now - self.last >= self.seconds and (self.also is None or self.also(sim)):
            self.last = now
            return True
        return False


@dataclass
class Callback:
    """``func(sim)`` whenever ``schedule`` is due; its wall time is added to the model's
    phase timer ``timer`` when one is named."""

    func: object
    schedule: object
    timer: str | None = None


class Simulation:
    """Advance ``model`` from ``t`` to ``stop_time`` (s), calling ``callbacks`` on their
    schedules after every step.

    ``t`` and ``step`` start where a checkpoint left them (or at 0). ``limit`` is the time-step
    limit that bound the latest step (``Model.time_step``).
    """

    def __init__(self, model, stop_time: float, callbacks=(), t: float = 0.0, step: int = 0):
        self.model = model
        self.stop_time = stop_time
        self.callbacks = list(callbacks)
        self.t = t
        self.step = step
        self.limit = ""
        self.diagnostics = None

    def next_landing(self) -> float:
        """The next simulated time a step must end on exactly."""
        return min([self.stop_time] + [cb.schedule.next_time(self.t) for cb in self.callbacks])

    def time_step(self):
        """Advance the model by one step, landing on the next scheduled time."""
        model = self.model
        target = self.next_landing()
        dt, limit = model.time_step(target - self.t)
        if dt < model.numerics.dt_min and target - self.t > model.numerics.dt_min:
            raise Divergence(f"t = {self.t:.4f} s, step {self.step}: time step collapsed to "
                             f"{dt:.3g} s (limit: {limit})")
        try:
            _, self.diagnostics = model.step(dt)
        except PressureSolveError as exc:
            raise Divergence(f"t = {self.t:.4f} s, step {self.step + 1}: {exc}") from None
        self.step += 1
        self.t += dt
        if abs(self.t - target) <= LANDING_TOL:  # on the scheduled time, exactly
            self.t = target
        self.limit = limit

    def run(self):
        """Step until ``stop_time``; raises :class:`Divergence` when the run goes unstable."""
        timers = self.model.timers
        while self.t < self.stop_time:
            self.time_step()
            for cb in self.callbacks:
                if cb.schedule.due(self):
                    t0 = time.perf_counter()
                    cb.func(self)
                    if cb.timer is not None:
                        timers[cb.timer] = timers.get(cb.timer, 0.0) + (time.perf_counter()
                                                                        - t0)
