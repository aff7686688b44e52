"""The time step of mfisph.simulation.model.Model."""

import numpy as np
from conftest import SCENES

from mfisph import load_scene
from mfisph.simulation.model import Model


def test_a_ballistic_spray_particle_does_not_set_the_time_step():
    """A fluid particle with no fluid neighbour (spray) flies ballistically and cannot make
    the pressure solve unstable: the advective limit ignores it. A particle that still has
    neighbours does count."""
    scene = load_scene(SCENES / "lock_exchange.yaml").with_run_options(dx=0.04)
    m = Model.from_scene(scene)
    ps = m.particles
    m.step(1e-3)  # the flow has a velocity, and the step knows who is isolated
    dt0, _ = m.time_step(1.0)
    spray = int(np.argmax(ps.y[:ps.nfluid]))
    ps.x[spray], ps.y[spray] = 0.5, 0.38  # 0.1 m above the water: nobody in its support
    m.step(1e-3)
    assert m.surface.ballistic[spray] and m.surface.ballistic.sum() == 1
    ps.u[spray] = 5.0
    dt1, lim1 = m.time_step(1.0)
    assert abs(dt1 - dt0) < 0.2 * dt0, (dt0, dt1, lim1)
    ps.u[spray] = 0.0
    ps.u[0] = 5.0  # a particle inside the fluid: it sets the step
    dt2, lim2 = m.time_step(1.0)
    assert lim2 == "cfl" and dt2 < 0.5 * dt0


def _steps_to(landing, limit, t_left):
    """The steps ``landing`` takes over ``t_left`` (s) at a constant limit ``limit`` (s)."""
    steps = []
    while t_left > 1e-12:
        dt, _ = landing.step(limit, "cfl", t_left)
        steps.append(dt)
        t_left -= dt
    return np.array(steps)


def test_even_landing_divides_the_interval_into_equal_steps():
    """0.1 s at a 5.87 ms limit: 17.04 limits fit, so 18 equal steps of 5.56 ms, none over
    the limit, ending on the landing time; the last-step rule instead takes 16 full steps and
    two of 3.08 ms."""
    from mfisph.simulation.model import EvenLanding, LastLanding

    even = _steps_to(EvenLanding(), 5.87e-3, 0.1)
    assert len(even) == 18
    assert np.allclose(even, 0.1 / 18, rtol=1e-12, atol=0.0)
    assert even.max() <= 5.87e-3 and abs(even.sum() - 0.1) < 1e-12
    last = _steps_to(LastLanding(), 5.87e-3, 0.1)
    assert len(last) == 18 and np.allclose(last[:16], 5.87e-3)
    assert np.allclose(last[16:], 0.5 * (0.1 - 16 * 5.87e-3))
    # an interval the limit divides exactly takes exactly that many steps
    assert len(_steps_to(EvenLanding(), 0.01, 0.1)) == 10
