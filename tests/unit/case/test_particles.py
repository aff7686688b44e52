"""The solid lattice cells that the wall guard uses: the wall as its particles make it."""

import numpy as np
import pytest
from conftest import SCENES

from mfisph import load_scene
from mfisph.case.particles import build_particles, solid_cells, solid_normals


@pytest.mark.parametrize("dx", [0.02, 0.01])
def test_no_fluid_particle_starts_in_a_solid_cell(dx):
    """Every fluid particle, including the row that the ramp's 45 degree face runs through,
    starts outside the solid cells, and every wall/dummy particle inside them."""
    scene = load_scene(SCENES / "ramp_three_fluid.yaml").with_run_options(dx=dx)
    ps = build_particles(scene, dx, 3)
    cells = solid_cells(scene, dx)
    nf = ps.nfluid
    assert not cells.contains(ps.x[:nf], ps.y[:nf]).any()
    assert cells.contains(ps.x[nf:], ps.y[nf:]).all()


def test_faces_lie_half_a_spacing_from_the_fluid_rows():
    """Flat bed: the face is y = 0, dx/2 from the fluid row. Slope: the first fluid row lies
    on x + y = 0.75, the wall row on x + y = 0.74; the staircase's tips reached the fluid row
    (between two fluid nodes), cut they stop halfway, at x + y = 0.745, so the face runs
    between the halfway line (through the wall nodes' cells) and the wall row (where two
    wall cells meet)."""
    dx = 0.01
    scene = load_scene(SCENES / "ramp_three_fluid.yaml").with_run_options(dx=dx)
    cells = solid_cells(scene, dx)
    assert not cells.contains(np.array([1.5]), np.array([1e-9]))[0]
    assert cells.contains(np.array([1.5]), np.array([-1e-9]))[0]
    # the fluid node (0.705, 0.045) on the slope line x + y = 0.75, moved along x
    x0, y0 = 0.705, 0.045
    assert not cells.contains(np.array([x0 - 0.4 * dx]), np.array([y0]))[0]
    assert cells.contains(np.array([x0 - 0.6 * dx]), np.array([y0]))[0]
    # lines parallel to the slope over one wall node's width (x + y = s)
    xs = np.linspace(0.690, 0.710, 41)
    for s, inside in ((0.75, False), (0.745 + 1e-6, False), (0.74 - 1e-6, True)):
        assert (cells.contains(xs, s - xs) == inside).all(), s
    # the wall node (0.695, 0.045): its cell reaches the halfway line straight out, no further
    assert cells.contains(np.array([0.6975 - 1e-6]), np.array([0.0475 - 1e-6]))[0]
    assert not cells.contains(np.array([0.6975 + 1e-6]), np.array([0.0475 + 1e-6]))[0]


def test_only_convex_corners_lose_their_tips():
    """A box tank's inner corners (fluid side) and flat faces keep the full cells; the
    outer corners of the walls' tops are cut, the bed corner is not."""
    dx = 0.01
    scene = load_scene(SCENES / "still_tank.yaml").with_run_options(dx=dx)
    cells = solid_cells(scene, dx)
    # the bed corner at (0, 0): the corner solid cell around (-0.005, -0.005) is whole
    assert cells.contains(np.array([-1e-6]), np.array([-1e-6]))[0]
    # the left wall's top (y = 0.35) at its inner edge x = 0: the cell's outer corner is cut
    assert not cells.contains(np.array([-1e-6]), np.array([0.35 - 1e-6]))[0]
    assert cells.contains(np.array([-0.004]), np.array([0.35 - 0.004]))[0]
    # on the ramp only the slope and the shelf's edge have tips, none on the bed or the walls
    ramp = solid_cells(load_scene(SCENES / "ramp_three_fluid.yaml"), dx)
    i, j, _ = np.nonzero(ramp.tips)
    x, y = ramp.x0 + (i + 0.5) * dx, ramp.y0 + (j + 0.5) * dx
    wet = (x > 0.0) & (x < 2.12) & (y < 0.5)
    assert np.allclose(x[wet] + y[wet], 0.74) and wet.sum() == 25


def test_solid_normals_point_out_of_the_walls():
    """Flat walls have the exact axis normals, the ramp's staircase and the tank's corners
    the diagonal; every normal is a unit vector."""
    sc = load_scene(SCENES / "ramp_three_fluid.yaml")
    ps = build_particles(sc, 0.02, 3)
    nx, ny = solid_normals(sc, 0.02, ps)
    x, y = ps.x[ps.nfluid:], ps.y[ps.nfluid:]
    assert np.allclose(np.hypot(nx, ny), 1.0)
    bed = (y < 0.0) & (x > 1.0) & (x < 2.0)
    assert np.allclose(nx[bed], 0.0) and np.allclose(ny[bed], 1.0)
    left = (x < 0.0) & (y > 0.3)
    right = (x > 2.12) & (y > 0.3)
    assert np.allclose(nx[left], 1.0) and np.allclose(nx[right], -1.0)
    face = (np.abs(x + y - 0.75) < 0.03) & (y > 0.05) & (y < 0.2)  # the 45 degree ramp face
    assert face.sum() > 5 and np.allclose(nx[face], ny[face], atol=0.3) and np.all(nx[face] > 0.4)
