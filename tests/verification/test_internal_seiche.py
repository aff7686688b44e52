"""The internal seiche: the first interfacial mode of two layers (1300 / 1000 kg/m3, 0.15 m
each, free surface on top) in a 0.5 m tank, against the linear two-layer theory
(:func:`mfisph.theory.interfacial_wave_period`, 2.619 s for the scene's geometry). Measured by
the gallery's own :class:`~mfisph.studies.gallery.InternalSeiche` at dx = 0.01 m over the
scene's 6 s (2.3 theory periods)."""

import numpy as np
import pytest
from conftest import SCENES

from mfisph import load_scene, run
from mfisph.io.trajectory import open_run
from mfisph.studies.gallery import InternalSeiche


@pytest.fixture(scope="module")
def seiche(tmp_path_factory):
    out = tmp_path_factory.mktemp("seiche") / "internal_seiche.nc"
    run(load_scene(SCENES / "internal_seiche.yaml").with_run_options(dx=0.01), out,
        progress=False)
    ds, _, _ = open_run(out)
    t, s, theory, _ = InternalSeiche.series(ds)
    ds.close()
    return InternalSeiche().row(out), t, s, theory


def test_theory_period_is_that_of_the_scene_geometry(seiche):
    row, *_ = seiche
    assert row["finished"] and row["n_lost_particles"] == 0
    assert row["h_lower_m"] == pytest.approx(0.15, abs=0.002)
    assert row["theory_period_s"] == pytest.approx(2.619, rel=2e-3)


def test_interface_starts_to_swing_as_linear_theory(seiche):
    """Over the first quarter period the mode amplitude follows a0 cos(2 pi t / T): the
    restoring force of the density step is right (measured: 8.3 % mean misfit of a0)."""
    _, t, s, theory = seiche
    s = s - s[t <= InternalSeiche.periods * theory].mean()
    q = t <= theory / 4
    misfit = np.mean(np.abs(s[q] - s[0] * np.cos(2 * np.pi * t[q] / theory))) / s[0]
    assert misfit < 0.10


def test_seiche_period_is_near_theory_and_no_energy_is_created(seiche):
    """Fitted damped cosine over 2.25 periods: period within the gallery's 3 % of theory
    (measured: -1.1 % at dx = 0.01, +0.07 % at 0.005, the gallery's run); the amplitude only
    decays."""
    row, *_ = seiche
    assert abs(row["period_error"]) <= InternalSeiche.tolerance
    assert row["amplitude_loss_per_half_period"] > 0.0
    assert not np.isfinite(row["breakdown_t_s"])


@pytest.mark.xfail(strict=True, reason="16 % of the amplitude lost per half period at dx = "
                   "0.01 (9.5 % at 0.005), against ~0 for nu = 1e-6: the rest state's particle "
                   "noise scrambles the wave (issue 9)")
def test_seiche_keeps_its_amplitude(seiche):
    row, *_ = seiche
    assert row["amplitude_loss_per_half_period"] < 0.05
