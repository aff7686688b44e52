"""Every numerical choice the paper leaves open, defaulted in one place.

Pu et al. (2016) give the scheme (eq 3-15) but not the kernel, the smoothing length, the
free-surface threshold, the wall layout, the time-step rule or the linear solver. Each of
those is a field of :class:`Numerics` below, with its default and the reason for it. A scene
may override any field under its ``numerics:`` key (unknown keys are errors); the resolved
set is written into the attributes of every output file.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, fields


@dataclass(frozen=True)
class Numerics:
    """Resolved numerical parameters of one run (SI units).

    Attributes
    ----------
    kernel : str
        Smoothing kernel, a key of :data:`mfisph.physics.kernels.KERNELS`. Default ``"wendland_c2"``
        (2-D quintic Wendland): no pairing instability and a positive Fourier transform,
        which the density-invariant source needs on a square lattice.
    h_over_dx : float
        Smoothing length h in units of the particle spacing; the support radius is 2h.
        Default 1.5 (24 neighbours on the starting lattice), with ``force_factor`` 0.1,
        ``wall_surface = dry`` and ``wall_density = rest``, the set measured together. Lock
        exchange with SPS to 1.1 s against the two-layer 0.446 m/s (health definitions,
        medians of cfl 0.09 / 0.1 / 0.11) at dx = 0.02 / 0.01 / 0.005: head speed -14.1 /
        -8.8 / -3.5 % with energy gains of 0.00 / 0.00 / 0.84 % of the released PE; with the
        earlier set (h = 1.3 dx, force_factor 0.125, ``fill``, ``integrated``) -15.9 / -9.8 /
        -6.2 % and 1.5 / 2.7 / 2.2 %. The paper's dx = 0.005 run to 2.155 s survives at
        cfl 0.1 both with output landings and with steps that divide each output interval
        evenly (the earlier set diverged at 1.70 s with even steps, and with ``rest`` walls
        at 1.91 s with landings), in 1951 steps instead of 2152, each about 20 % dearer.
        1.4 dx survives too but is -6.7 / -5.3 % slow there with 2.2 % energy gain. Its cost
        is at coarse lattices: with 15 particles across a 0.3 m tank (dx = 0.02) three
        layers at rest carry an 18.8 % pressure error (1.4 % at dx = 0.01; h = 1.3 dx: 2.3 %)
        and the dam break's surge runs 12.5 % behind Martin & Moyce (5.7 % at dx = 0.01),
        so the verification tests of those scenes run at dx = 0.01.
    cfl : float
        Advective time-step factor: dt <= cfl * h / max|u|, the maximum over the fluid
        particles that had a fluid neighbour at the last step (a ballistic spray particle
        does not set the step). Default 0.3. With free-slip walls (``wall_slip = free``), the
        extrapolated surface rows and ``force_factor`` 0.15 (the defaults), through the whole
        set of sweeps (``snakemake -j2 all stress validate gallery spread budget surface`` from
        emptied result folders, 9 min 19 s against 11 min 44 s with 0.25): the dx = 0.005
        lock exchange to 2.155 s in 690 steps instead of 843 at +0.8 % against the two-layer
        theory (-0.3 %), dx = 0.01 in 391 instead of 418 at -4.3 % (-3.8 %), dx = 0.02 the
        same run (the body-force limit sets its steps); the spread's medians -9.1 / -3.1 /
        +1.4 % (-9.1 / -3.2 / -0.2 %) with ranges 5.6 / 4.1 / 1.6 points (5.6 / 5.5 / 2.8),
        under the lid -11.8 / -0.5 / +1.1 % (-11.8 / -0.5 / +1.9 %); no energy gain in any
        run, every stress run stable; the heavy releases under the lid faster (3000 kg/m3:
        -11.6 against -17.3 % with the 0.25 m lock, -11.0 against -14.2 % with the 0.5 m
        one); the wall guard 13 / 23 / 28 times in the lock exchange (13 / 11 / 22), 125 on
        the ramp (104), 45 / 97 / 357 in the dam break (26 / 74 / 377), whose surge error is
        10.9 / 4.3 / 4.4 % (10.9 / 4.0 / 3.9 %); the energy budget to 1 s -7.7 / -4.5 / -1.9
        % (-7.7 / -3.0 / -0.6 %). With the walls at rest in the viscous sums (the defaults
        before) 0.3 ran the dx = 0.005 lock exchange in 690 steps at +1.1 %, but slowed the
        dx = 0.01 front (the pipeline's run -5.3 against -4.5 %) and the heavy releases under
        the lid (3000 kg/m3: -16.4 against -9.0 %), and 0.25 stayed then. The
        rest was measured with the Dirichlet
        surface rows and ``force_factor`` 0.1. At dx = 0.02 and 0.01 the body-force limit
        sets the step of the lock exchange from cfl ~0.14 and ~0.18 on, so there 0.2 and 0.25
        are one run (-4.8 and -5.5 % against the two-layer theory to 2.155 s, no energy
        gain); at dx = 0.005 0.25 runs it in 851 steps instead of 1008 with 0.2, +0.1 against
        -0.5 %, no energy gain in either, and 15-18 % less wall time (31.0 / 32.3 against
        36.3 / 39.7 s on 2 threads, alternating in one sitting, ``mfisph wallclock ...
        --set cfl=C``); the spread's five output intervals at dx = 0.005 give -0.6 ... +0.5 %
        (median 0.0 %, no energy gain) against -0.4 ... +3.7 % with 0.2 (median +0.2 %).
        The ramp at dx = 0.01 is body-force limited too (the same 884 steps); the dam break's
        surge at T = 3.345 runs -11.9 / -5.6 / -1.7 % at dx = 0.02 / 0.01 / 0.005 with 34 /
        64 / 285 wall-guard events (0.2: -12.0 / -6.5 / -0.9 %, 20 / 131 / 350). With the mean
        pair pressure (``interface_pressure = mean``) the dx = 0.005 run gained 0.43 % of the
        released PE at cfl 0.25 against 0.29 % at 0.2, and 0.2 was kept as a margin; at 0.1
        (``density_reinit`` 0, ``density_timescale = step``) the front was -14.1 / -8.6 /
        -2.6 % in twice the steps.
    visc_factor : float
        Viscous limit dt <= visc_factor * h^2 / max(nu + nu_t). Default 0.125.
    force_factor : float
        Body-force limit dt <= force_factor * sqrt(h / |g|). Default 0.15, which the
        extrapolated surface rows (``free_surface_pressure``) allow: what set this limit was
        the free surface's top row, which with P = 0 at its own centres feels about half the
        pressure force that holds it up and falls into the second row; with a longer step it
        lands harder (the lock exchange at dx = 0.02 with the Dirichlet rows and 0.125: a
        top-row particle over the light fluid reached 1.04-1.06 n0 and 23 kPa at step 10 and
        the corner particle beside it left the tank at 5.8 m/s; with 0.15 every Dirichlet run
        of ``snakemake -j2 surface`` but the dx = 0.005 lock exchange diverges within 0.5 s).
        With the extrapolated rows the lock exchange with SPS to 2.155 s runs with no energy
        gain at 0.125 / 0.15 / 0.2: -6.6 / -4.5 / -8.2 % at dx = 0.02 and -4.5 / -4.5 / -3.3 %
        at 0.01 against the two-layer theory, in 345 / 302 / 222 and 476 / 403 / 375 steps
        (0.1: 431 and 562), the wall guard 4 / 10 / 18 and 12 / 25 / 38 times; 0.15 at
        dx = 0.005 +0.7 % in 796 steps (0.1: 851, cfl sets most of its steps). With 0.15 the
        whole set of sweeps (``snakemake -j2 all stress validate gallery spread budget``)
        took 6 min 51 s against ~10 min with 0.1 and the Dirichlet rows, every stress run
        stable (``docs/results.md``).
    dt_max : float
        Hard cap on the step, s. Default 0.01.
    dt_min : float
        A step shorter than this means the run has collapsed: it stops with an error. 1e-7 s.
    step_landing : str
        How the steps meet the times a step must end on (outputs, snapshots, the end).
        ``"even"`` (default): each interval is divided into equal steps, dt = t_left /
        ceil(t_left / dt_limit), so the step changes only as the limit does
        (:class:`~mfisph.simulation.model.EvenLanding`). ``"last"``: full steps, the last one
        or two shortened to land. The density term of the source scales as 1/(dt max(dt, tau))
        (``density_timescale``), so its share of the pressure doubles in a half step: in the
        still tank at dx = 0.01 the pressure gradient below 0.75 H is 1.010 rho g in a full
        step and 1.027 / 1.032 rho g in the two half steps before each output, which is
        where ``"last"`` writes its frames, and the next six steps ring back. Measured on the
        frames (mean |p - p_hydrostatic| below 0.75 H, last five frames, fraction of the bed
        pressure; ``"even"`` against ``"last"``): still tank dx = 0.02 / 0.01 to 5 s 0.48 /
        0.31 % against 1.98 / 2.03 %, two layers at rest (``stratified_rest``, dx = 0.01)
        0.30 against 1.80 %, three layers at rest (the gallery, 2 s) 0.30 / 0.27 % against
        1.85 / 1.03 %; the spurious speeds stay (peaks 0.073 / 0.052 / 0.062 m/s against
        0.078 / 0.053 / 0.063). Through the whole set of sweeps (``snakemake -j2 all stress
        validate gallery spread budget surface`` from emptied result folders) the lock
        exchange's head speed stays inside its spread over output intervals (the ``spread``
        study's medians -7.8 / -2.2 / -0.3 % at dx = 0.02 / 0.01 / 0.005, ranges 5.6 / 4.0 /
        2.2 points, against -8.7 / -2.9 / +0.4 %, 5.8 / 3.1 / 0.7), every stress run stays
        stable with no energy gain, the 20 s stratified tank ends at 0.031 m/s (0.074), and
        the ramp's wall guard fires 312 times (365).
    free_surface_threshold : float
        A particle is on the free surface (P = 0, paper 4.2) when its number density falls
        below this fraction of the full-support lattice value. Default 0.9: on the starting
        lattice it flags the top row only (fill 0.75 at h = 1.5 dx) and leaves the second
        (0.98) in the PPE. Measured with the Dirichlet surface rows and ``force_factor`` 0.1:
        0.95 flags more of the particles just under a disordered surface
        (the lock exchange at dx = 0.01 to 1.1 s: 98 flagged on average against 77) and
        lets it run without a floor (``pressure_floor``), but with the floor it moves the
        front only inside its spread: over the ``spread`` study's five output intervals
        (``snakemake -j2 spread``, against the theory for each lattice's depth) medians -8.5
        / -1.4 / -0.2 % at dx = 0.02 / 0.01 / 0.005 (ranges 1.9 / 2.2 / 4.1 points) against
        -7.4 / -1.6 / 0.0 % (4.9 / 4.6 / 1.1) with 0.9, no energy gain in any; and it flags
        more particles deep in the fluid (more than 4 dx below the top of their column, two
        dx wide: 17 against 2 over that run's 24 frames, the deepest 14.2 against 5.7 dx
        down).
    free_surface_detection : str
        How a fluid particle is found on the free surface. ``"fill"``: the
        ``free_surface_threshold`` test. ``"scan"``: Marrone et al. (2010): the smallest
        eigenvalue lam of the support's moment matrix (1 on a full support; 0.50-0.58 on the
        starting lattice's top row, 0.84-0.88 on the second) flags lam <= 0.2 as surface,
        and for 0.2 < lam <= 0.75 a particle is on the surface unless a neighbour lies in
        the scan region on the empty side of its support
        (:class:`~mfisph.physics.terms.ScanRegionSurface`). Default ``"fill"``. The fill test
        leaves gaps in a disordered surface: still tank at dx = 0.01 to 5 s, the highest
        particle of 25 of the 50 columns one dx wide is not flagged at the end (the top row
        sinks 0.2 dx into the second within 0.06 s and fills its support past 0.9), the scan
        leaves 11. But with ``free_surface_pressure = dirichlet`` those gaps carry the top
        row: flagged, it is held at P = 0 at its sunken centres, and the still tank ends
        far noisier (peak 1.00 against 0.18 m/s over 5 s, median 0.032 against 0.015 m/s at
        the end, 868 wall-guard events against 0, a deep row clamped in 515 of 1303 steps
        against 5), the lock exchange with SPS to 1.1 s -6.0 / -5.5 % against the two-layer
        theory at dx = 0.02 / 0.01 (fill: -5.9 / -4.5 %) with 71 / 201 wall-guard events (0 /
        0). With ``extrapolated`` surface rows it closes every gap (0 of 50) and the still
        tank ends as quiet (median 0.012 m/s in both, peak at the end 0.045 against 0.067,
        over the 5 s 0.099 against 0.069), but the lock exchange runs -10.2 / -6.8 % (fill:
        -8.6 / -4.2 %) (``mfisph run config/scenes/still_tank.yaml --dx 0.01 --t-end 5
        --set free_surface_detection=scan``; ``mfisph run config/scenes/lock_exchange.yaml
        --dx D --turbulence on --t-end 1.1 --set ...``, ``mfisph health``).
    wall_surface : str
        Which wall particles hold P = 0 (with their dummies) in a free-surface scene.
        ``"fill"``: the fluid's test above. ``"dry"``: those whose highest fluid neighbour
        lies more than dx/2 below them (heights along gravity), so only the wall above the
        water. Default ``"dry"``. With ``"fill"``, on the still tank's starting lattice, the
        two bed-corner wall particles hold P = 0 (their own support reaches past the solid
        lattice kept, which reads as empty: ``tests/unit/physics/test_terms.py``, a strict
        xfail), and the first pressure solve from rest then gives 0.62 of the hydrostatic
        bed pressure at dx = 0.02 instead of 0.87-0.89 (the P = 0 rows sit dx/2 below the
        water line: 0.95 is the most it can give); the wall particle beside the water line
        (filled 0.75-0.9) also changes flag every few steps, which at h = 1.5 dx moved the
        whole still tank's pressure by +-30 % of hydrostatic in a five-step cycle.
    interface_tolerance : float
        Paper 4.3: a fluid particle is an interface particle when its Shepard-normalised
        eq-10 density differs from its own rest density by more than this fraction of the
        smallest density gap between the scene's fluids. Default 0.1.
    ppe_solver : str
        ``"amg"`` (smoothed-aggregation AMG preconditioning BiCGSTAB, :mod:`mfisph.ppe.amg`) or
        ``"direct"`` (SuperLU, for reference). Default ``"amg"``.
    ppe_rtol : float
        Relative residual ||b - A p|| / ||b|| (the true residual, not BiCGSTAB's recurrence)
        the iterative PPE solve must reach. Default 1e-6. Lock exchange with SPS to 1.1 s at
        cfl 0.09 / 0.1 / 0.11, head speed against 0.446 m/s with 1e-6 (1e-8): -13.8 / -14.1 /
        -12.7 % (-14.9 / -14.1 / -12.7) at dx = 0.02, -8.6 / -8.6 / -5.9 % (-8.8 / -8.8 /
        -5.9) at 0.01, -5.2 / -2.6 / -1.8 % (-4.3 / -2.7 / -3.5) at 0.005, energy gains equal
        within 0.05 points; the dx = 0.005 run to 2.155 s runs through with the output-landing
        and with evenly divided steps. A solve takes 5.5 iterations instead of 7.4 (22 against
        32 ms on 20 captured systems of that run). With a convergence test on BiCGSTAB's
        recurrence alone, 1e-6 once let a dx = 0.005 run diverge; the test is on the true
        residual.
    ppe_rebuild_every : int
        Rebuild the AMG hierarchy every this many steps (and whenever a solve needs over
        twice the iterations of the first one after a rebuild); in between only the
        fine-level matrix is swapped in. Default 20 (10^4 unknowns: the set-up is ~3 times
        a solve, and the iteration count grew by ~1 over 20 steps).
    ppe_amg_theta : float
        Strength-of-connection threshold of the AMG aggregation (pyamg's ``symmetric``
        measure): couplings weaker than theta times the row's strongest are ignored when
        aggregating. Default 0.1. The PPE's 20-neighbour stencil with theta = 0 coarsens
        10 362 unknowns to 408 in one level (aggregates of ~25 particles: a weak coarse
        correction); theta = 0.05 / 0.1 give 1139 / 1675 and two more levels. dx = 0.005
        lock exchange with SPS to 0.3 s, 2 threads: 2435 / 1405 / 1209 BiCGSTAB iterations,
        PPE solve 7.05 / 5.1-5.4 / 5.6 s for theta = 0 / 0.05 / 0.1 (0.25 falls apart: 62
        iterations per solve on a captured matrix). To 2.155 s the run diverges at t =
        1.509 s with theta = 0 and at 1.889 s with 0.05, and runs through with 0.1 (9.3
        iterations per step): at this resolution the step is only marginally stable, and
        round-off-level changes decide whether it survives.
    ppe_amg_prolongation : str
        How the AMG smooths its tentative prolongation. ``"filtered"`` (default): the
        Jacobi smoothing step uses only the strong couplings of A (those of the aggregation's
        strength pattern; pyamg's ``filter_entries``), with each row's update projected so
        that the near-nullspace candidate is still interpolated exactly; ``"full"``: all of
        A. The PPE's wide stencil (~26 non-zeros per row) made the full smoothing's coarse
        operators dense (52 and 105 non-zeros per row on levels 1 and 2 at dx = 0.005,
        operator complexity 1.56); filtered, 1.17, with the same iterations per solve (6.4
        against 6.5 on 40 captured systems of the dx = 0.005 lock exchange) and a solve
        22.5 instead of 33.5 ms, the set-up 2.6 instead of 4.9 ms per step amortised. At
        1.6e5 particles the full hierarchy needed 11.3 iterations per step, the filtered
        5.3 (``mfisph scaling``, docs/performance.md). Round-off-level differences in the
        pressures: the dx = 0.005 lock exchange took 1023 instead of 1039 steps, head
        speed -0.7 against -0.9 %, energy gain 0.29 % both.
    ppe_amg_restriction : str
        The AMG's restriction. ``"transpose"`` (default): R = P^T, the symmetric hierarchy
        (the aggregation's candidate and the prolongation's smoothing done once);
        ``"adjoint"``: R smoothed with A^T like P with A (pyamg's nonsymmetric set-up), as the
        PPE's mirrored dummies make A slightly nonsymmetric. On 20 captured systems of the dx
        = 0.005 lock exchange (t = 0.5 s, 10 362 unknowns, the hierarchy built on the first
        and the rest swapped in, warm start, 1e-6): set-up 24 against 36 ms, 6.1 against 6.3
        BiCGSTAB iterations per solve, 17.0 against 18.8 ms per solve with the set-up
        (medians of four alternating passes, 2 threads). With ``ppe_system = symmetric`` (CG)
        the restriction is always P^T.
    ppe_row_order : str
        The numbering of the PPE's rows. ``"cells"`` (default): at every scheduled
        hierarchy rebuild (``ppe_rebuild_every``) the rows are sorted by the cell of the
        neighbour search (side 2h) their particle is in, so that each block of the parallel
        Gauss-Seidel smoother is a band of the tank; ``"particle"``: particle order for the
        whole run, which the flow scrambles (at t = 1.5 s of the dx = 0.005 lock exchange
        a solve takes 6.85 iterations in particle order, 7.25 in a random one, 6.40 in
        cells). dx = 0.005 lock exchange, the two alternating in one process from one
        state (``mfisph setting-speed``): from 1.0 s 43.1 against 45.1 ms per step (PPE
        solve 23.5 / 25.0, assembly 6.6 / 7.4 ms: a row's columns come nearly sorted),
        from 2.0 s 41.3 against 45.5; at dx = 0.01 (a fine level under the block split's
        4096 rows) the same 12.3 ms. The pressures differ at the solver's tolerance: the
        run to 2.155 s took 1044 instead of 1023 steps, head speed -0.8 % and energy gain
        0.29 % in both.
    ppe_system : str
        Which matrix the PPE is and which Krylov method solves it. ``"mirrored"`` (default):
        the rows of the fluid and wall particles as :func:`~mfisph.ppe.pressure.assemble`
        builds them, each dummy's pair moved to its wall parent's column; not symmetric (a
        fluid row sees a wall's dummies, the wall row does not see the fluid), so BiCGSTAB
        with two V-cycles per iteration. ``"symmetric"``: each wall row also carries the
        pairs of the dummies that mirror it (the Galerkin form Q^T A Q of P_dummy = P_wall,
        not their sources: a dummy holds no fluid), which makes the matrix symmetric positive
        definite, solved by conjugate gradients with one V-cycle of the symmetric hierarchy
        per iteration (:func:`~mfisph.ppe.amg._pcg`); the fluid rows and the right-hand side
        are the same. dx = 0.005 lock exchange with SPS to 2.155 s on 2 threads, whole
        process, alternating mirrored / symmetric three times (``mfisph wallclock ...
        --repeats 1 --set ppe_system=S``): 20.6 / 19.6, 21.3 / 21.5, 21.5 / 19.5 s (medians
        21.3 / 19.6 s), 849 / 824 steps, 5.5 BiCGSTAB against 9.4 CG iterations per step,
        PPE solve 9.6-10.2 against 8.6-9.6 s, head speed +0.4 / +1.6 % against the two-layer
        theory. Through the whole set of sweeps (``snakemake -j2 all stress validate gallery
        spread budget surface`` from emptied result folders, symmetric against mirrored): the
        lock exchange -7.3 / -3.1 / +1.5 % at dx = 0.02 / 0.01 / 0.005 (-8.2 / -2.3 / +0.3),
        the spread's medians -8.3 / -2.9 / +1.6 % (-7.8 / -2.2 / -0.6), no energy gain in
        any run, the standing wave damped 1.0 / 3.2 % per half period (2.9 / 3.7), but the
        wall particles hold less: the wall guard fires 18 / 46 / 36 times in the lock
        exchange (11 / 28 / 28), 184 times in the stress sweep (117) and 414 on the ramp
        (329), the issue that keeps ``mirrored`` the default. With the dummies' sources
        added to their wall's row as well (the Galerkin right-hand side Q^T b) the guard
        fired less (12 / 18 / 24, the ramp 232) but the front ran -13.0 / -4.0 / +0.1 % and
        the spread at dx = 0.005 gained 0.20 % of the released PE in one of its runs.
    ppe_maxiter : int
        Iteration cap; not reaching ``ppe_rtol`` stops the run with an error. Default 200.
    wall_layers : int
        Layers of solid particles (1 wall + dummies); 0 means ceil(2h/dx), enough to give
        every near-wall fluid particle a full kernel support. Default 0.
    projection : str
        The pressure step. ``"compact"``: the eq-12 Laplacian (:mod:`mfisph.ppe.pressure`),
        its pressure floor and ``pressure_gradient``, dummies mirroring their wall.
        ``"exact"``: the product of the source's SPH divergence and the gradient the
        correction applies (volume-symmetric; renormalised on free-surface particles), so the
        corrected velocity meets the source to round-off, with the walls' pressure
        extrapolated from the fluid with its hydrostatic part (Adami et al. 2012) instead of
        being unknowns; no floor (:mod:`mfisph.ppe.projection`; ``pressure_gradient``,
        ``pressure_floor``, ``wall_density`` and the ``ppe_*`` solver settings do not act).
        Default ``"compact"``. With the extrapolated surface rows and ``force_factor`` 0.15
        (the latest ``snakemake -j2 projection``): still tank to 5 s peak 0.0070 against 0.078
        m/s at dx = 0.02, median at the end 0.0037 against 0.011 m/s at 0.01 (peak 0.075
        against 0.053), the lock exchange -19.1 / -14.4 % against -6.2 / -4.4 % of the theory
        for each lattice's depth at dx = 0.02 / 0.01, energy gain 0.19 / 0.02 %, the wall
        guard 41 / 27 times (10 / 25). Measured with ``"exact"`` earlier (the Dirichlet rows,
        ``force_factor`` 0.1, the other defaults of then): still water holds far better but
        not yet well enough (dx = 0.02 to
        5 s: peak speed 0.0058 m/s, 0.0013 over the first second, against 0.206 with
        ``"compact"``; dx = 0.01: median 0.004 against 0.013 m/s at 5 s, peak 0.070 against
        0.139), the column does not settle (-0.014 against -0.44 mm at dx = 0.01), and the
        lock exchange (SPS, to 2.155 s) gains 0.11 / 0.01 % of the released PE at dx = 0.02 /
        0.01 with no pressure floor; but its front runs -15.3 / -14.0 % off the two-layer
        theory (compact: -7.7 / -4.4 %) and the wall guard fires 25 / 186 times (1 / 10); the
        scheme dissipates (17-19 % of the released PE by 1.0 s, nearly all of it the
        pressure's work on the last velocity's divergence at the new positions; a shorter step
        dissipates less but leaves the front as slow), the standing
        wave and the internal seiche lose 3-8x the compact step's amplitude per half period,
        and the dam break at dx = 0.01 loses a run-up particle through the wall. Closed boxes
        are refused. Its sparse products and SuperLU solve cost 6-10x the compact step, so it
        is for measurements at dx >= 0.01 (``docs/results.md``).
    pressure_gradient : str
        ``"volume_symmetric"``: (1/rho_a) sum V_b (P_a + P_b) grad W (Colagrossi & Landrini
        2003; equals eq 11 for one fluid but has no spurious force at a density jump);
        ``"local_symmetric"``: the same with both pressures measured from the lowest pressure
        among a and its neighbours (``operators.pressure_acceleration``); ``"difference"``:
        (P_b - P_a). Default ``"local_symmetric"``: the plain symmetric form diverged at the
        bed of a 0.5 m deep tank; the difference form (as the renormalised forms of Bonet &
        Lok 1999 do) lets particles pair and leak through walls.
    interface_pressure : str
        The pair pressure of the symmetric gradient forms. ``"mean"``: (P_a + P_b)/2, so a
        light particle next to a heavy one is accelerated by its neighbour's pressure with
        1/rho_a where the eq-12 Laplacian the PPE inverts assumes 2/(rho_a + rho_b): the
        correction overshoots the pressure's intent at every interface pair by (rho_b -
        rho_a)/(rho_a + rho_b) (13 % at the paper's 1300 / 1000 kg/m3, 82 % at 10000 / 1000).
        ``"weighted"``: (rho_b P_a + rho_a P_b)/(rho_a + rho_b) (Hu & Adams 2006), the same
        within one fluid, whose P_b enters with 2/(rho_a + rho_b) as in the Laplacian; the
        pair forces stay equal and opposite. The local base is taken off both pressures
        before the weighting. Default ``"weighted"``: the lock exchange at 10000 / 1000 kg/m3
        no longer needs the deep pressure floor (``pressure_floor``), and at the paper's
        densities (SPS, ``pressure_floor = everywhere`` in both) the front is as close and
        the dx = 0.005 run gains no energy: -4.3 / -5.1 % against the two-layer theory at
        dx = 0.02 / 0.01 to 1.1 s (``mean``: -5.9 / -4.5 %), dx = 0.005 to 2.155 s -0.9 %
        with an energy gain of 0.00 % (``mean``: -0.8 %, 0.29 %).
    surface_gradient : str
        The pressure gradient on free-surface particles (P = 0, paper 4.2) in the compact
        projection. ``"bulk"``: the ``pressure_gradient`` form there too. ``"renormalised"``: M^-1
        sum_b V_b (P_b - P_a) grad_a W_ab with the moment matrix M of the particle's own support
        (:func:`~mfisph.physics.operators.renormalised_pressure_acceleration`), exact for a linear
        pressure; a particle whose M has a smallest eigenvalue below 0.25 (a thin jet, spray) keeps
        the bulk form. On the half support of the surface the bulk forms give half of the vertical
        gradient (the lattice's top row has M = diag(0.74, 0.50); with P_a = 0 and P_b >= 0 the
        three forms are the same sum there): the top row's pressure force is 0.51 g with the
        hydrostatic pressure, 0.54 g in the first solve, so it sinks 0.2 dx into the second row
        within 0.06 s and the two ring against each other. Default ``"bulk"``: ``"renormalised"``
        holds the surface in the first seconds (still tank at dx = 0.01: kinetic energy 7x lower at
        0.1 s, peak speed over the first 2 s 0.071 against 0.139 m/s; deep clamps in the lock
        exchange to 2.155 s in 6 / 1 / 38 steps at dx = 0.02 / 0.01 / 0.005 against 27 / 45 / 194;
        standing-wave damping 4.6 / 2.4 % per half period against 6.4 / 3.2), but the surface
        particles then slide and hop, unrestrained by the row beneath (still tank peak 0.179 against
        0.075 m/s at 5 s; the 20 s stratified tank 0.32 against 0.12 m/s at the end) and the
        internal seiche damps 20.1 / 8.2 % per half period at dx = 0.01 / 0.005 (13.5 / 7.8)
        (``docs/results.md``). Closed boxes have no free surface and are unaffected; the exact
        projection has renormalised surface rows of its own (:mod:`mfisph.ppe.projection`).
    free_surface_pressure : str
        How the free-surface particles (paper 4.2) enter the compact PPE. ``"dirichlet"``: they
        hold P = 0, at their own centres, dx/2 below the water line of the starting lattice.
        ``"extrapolated"``: they solve a PPE row of their own whose missing neighbours' pressure
        is extrapolated linearly to P = 0 at dx/2 above the particle along the support's
        outward normal, and take the difference form of the pressure gradient completed by the
        same missing neighbours instead of ``pressure_gradient``'s (``surface_gradient`` then
        does not act); a surface particle with a thin support (spray, a jet) keeps P = 0
        (:class:`~mfisph.physics.terms.ExtrapolatedSurface`). A hydrostatic pressure meets those
        rows on the starting lattice and holds the top row up with g (the Dirichlet rows with
        the bulk form: about half). Default ``"extrapolated"``, with ``force_factor`` 0.15,
        which the Dirichlet rows do not survive. Against the Dirichlet rows at 0.1 (the
        earlier defaults; all from the two full sets of sweeps, ``snakemake -j2 all stress
        validate gallery spread budget``, and the still states of ``snakemake -j2 surface``
        run at each default, ``docs/results.md``): still tank to 5 s at dx = 0.02 / 0.01 and
        two layers at rest at 0.01, peak speed 0.078 / 0.053 / 0.063 against 0.175 / 0.122 /
        0.131 m/s (the extrapolated rows at 0.1: 0.065 / 0.070 / 0.067), median at the end
        0.015 / 0.011 / 0.011 against 0.021 / 0.013 / 0.014 m/s; the pipeline's lock
        exchange to 2.155 s -4.5 / -4.5 / +0.7 % against -4.8 / -5.5 / +0.1 % of 0.446 m/s at
        dx = 0.02 / 0.01 / 0.005, in 302 / 403 / 796 steps
        against 431 / 562 / 851, no energy gain in either, deep negative rows in 0 / 1 / 7
        steps against 14 / 31 / 98, the wall guard 10 / 25 / 27 against 4 / 4 / 6 times; the
        spread's medians -8.7 / -2.9 / +0.4 % against -7.4 / -1.6 / 0.0 % of the theory for
        each lattice's depth; all 18 stress runs stable (17); dam break surge at T = 3.345
        -10.7 / -4.1 / +0.5 % against -11.9 / -5.6 / -1.7 %, the wall guard 36 / 76 / 372
        against 34 / 64 / 285; standing-wave damping 2.7 / 3.8 % per half period at dx = 0.02
        / 0.01 against 4.8 / 2.9 %; the internal seiche 15.0 / 9.3 % against 16.7 / 8.6 %, its
        period +1.9 / +1.0 % against +0.9 / +0.7 %; the ramp at dx = 0.01 in 613 steps
        against 884, its intrusion 0.273 against 0.274 m/s, the wall guard 365 against 376
        times. Closed boxes and the exact projection are unaffected.
    position_update : str
        ``"central"``: r(t+dt) = r + (u + u(t+dt))/2 dt, the paper's eq 9; ``"projected"``:
        r(t+dt) = r + u(t+dt) dt, the positions whose density the PPE corrected. Default
        ``"central"``. Through the whole set of sweeps (``docs/results.md``, The projected
        position update) ``"projected"`` removes the central update's step-to-step ringing of
        the pressure level at dx = 0.005 (4.7 against 1.7 % rms change per step over 150
        steps), runs the lock exchange's front at -7.5 / +1.6 / +2.6 % against -8.2 / -4.3 /
        +0.8 % at dx = 0.02 / 0.01 / 0.005 and fires the wall guard less often (lock exchanges
        26 against 64 times, the stress sweep 66 against 109), but damps the standing wave
        5.4 / 5.2 % per half period against 3.0 / 3.7 % and the seiche 17.8 / 10.3 % against
        15.3 / 8.5 %, fires the guard 156 against 125 times on the ramp and gains 0.4 % of the
        released PE after the settling at dx = 0.005 (central: loses 1.9 %).
    density_reinit : float
        With the continuity source, the fraction of the gap between the integrated and the
        summed number density closed each step where the support is full (n_int alone keeps
        no memory of where the particles are, so a disordered set drifts from its own
        density unseen); 0 disables. Default 0.02. Measured with ``density_timescale =
        step``: lock exchange with SPS to 1.1 s against 0.446 m/s at cfl 0.2, free surface:
        -11.3 / -2.6 / +0.8 % at dx = 0.02 / 0.01 / 0.005 (0 gives -13.6 / -5.2 / +0.1 %,
        medians over cfl 0.18 / 0.2 / 0.22); under the lid -9.7 / -0.6 / -0.3 % (0: -15.6 /
        -11.9 / -0.9 %). It keeps runs alive where 0 fails: the 20 s lock exchange and
        stratified tank (dx = 0.02) with no energy gain (0: diverged at 11.95 s; 14.9 %),
        density ratio 10 at dx = 0.01 to 1 s (0: diverged in ten steps), the Rayleigh-Taylor
        box at dx = 0.01 to t = 5 (0: 3.85 s), jitter 0.2 with no energy gain (0: 2.66 %).
        Its costs: the dx = 0.005 lock exchange gains 1.1 % of the released PE (0: 0.5 %;
        0.01 and 0.05 give 1.3 and 0.9 %), the internal seiche damps 18 % per half period
        at dx = 0.01 (0: 13 %), and still water's spurious peak speed is ~15 % higher. With
        ``"step"`` a short step made it unstable (the ramp at cfl 0.05 diverged at 2.24 s);
        ``density_timescale = body_force`` removed that.
    density_reinit_target : str
        Where the summed number density that ``density_reinit`` pulls n_int towards is
        measured. ``"predicted"``: n* at the predicted positions r* of the step (eq 7's n*),
        which still hold the compression the step's pressure then removes. ``"moved"``: at
        the positions the step moved the particles to, summed at the start of the next step
        on the neighbour list that step builds anyway (one kernel sum, no search). Default
        ``"moved"``. Near the bed and wherever u* converges, n* exceeds the density the
        step ends with, so ``"predicted"`` keeps n_int too high there and the density term
        asks for an expansion the particles then make: the set dilates, and the centre of
        mass rises. Lock exchange with SPS to 1.1 s, dx = 0.005, cfl 0.18 / 0.2 / 0.22:
        ``"moved"`` -0.2 / -1.0 / +0.2 % against 0.446 m/s with energy gains of 0.42 / 0.32
        / 0.55 % of the released PE (``"predicted"``: -2.3 / -1.3 / -0.1 %, 1.09 / 1.36 /
        1.58 %); to 2.155 s -1.0 % and 0.29 % (1.26 %); at dx = 0.02 / 0.01 -5.9 / -4.5 %,
        no energy gain (-5.8 / -2.9 %, inside the spread of ``snakemake -j2 spread``).
        Still water and two layers at rest at dx = 0.01 to 5 s are unchanged (peak 0.139 /
        0.148 m/s against 0.123 / 0.136). Inactive with ``density_reinit`` 0.
    density_timescale : str
        The time over which the source's density term asks for a density error to be corrected.
        ``"step"``: one step, gamma (n0 - n)/(n0 dt^2) (eq 7). ``"body_force"``: at least the
        body-force step tau = ``force_factor`` sqrt(h/|g|), gamma (n0 - n)/(n0 dt max(dt, tau)),
        so a step shorter than tau corrects the fraction dt/tau of the error. Default
        ``"body_force"``. Corrected in one step, the displacement an error asks for is the same
        whatever dt, so the velocity it leaves grows as 1/dt and every short step kicks the
        particles: the half steps that land on output times (two even steps where fewer than two
        full ones remain) did so once per output interval, and with ``"step"`` the lock
        exchange's head speed depended on when the outputs fall. With ``density_reinit_target =
        predicted``, SPS to 1.1 s against 0.446 m/s, outputs every 0.04 / 0.05 / 0.0625 / 0.08 /
        0.1 s (the scene's is 0.05): at dx = 0.02 ``"step"`` gives -17.1 / -11.3 / -4.5 / -6.8 /
        -5.5 %, ``"body_force"`` -6.9 / -5.8 / -4.5 / -5.6 / -5.1 %; at dx = 0.01 -2.7 / -2.6 /
        -4.8 / -2.5 / -7.4 % against -4.8 / -2.9 / -3.4 / -4.8 / -6.8 % (no energy gain in any
        of the 20 runs). At dx = 0.005 (cfl 0.18 / 0.2 / 0.22) it gives -2.3 / -1.3 / -0.1 %
        with energy gains of 1.09 / 1.36 / 1.58 % of the released PE (``"step"``: +0.1 / +0.8 /
        +0.6 %, 1.06 / 1.16 / 1.54 %). A short step is no longer the less stable one: the ramp
        at dx = 0.01 and cfl 0.05 diverged at t = 2.24 s with ``"step"`` and runs to 3.4 s with
        ``"body_force"``; the dx = 0.005 lock exchange at cfl 0.25 passed through a burst at 1.6
        s with ``"step"`` (+206 % energy) and runs cleanly with ``"body_force"`` (+0.8 %, 1.62
        %); the 20 s stratified tank of the stress sweep ends at 0.092 m/s (``"step"``: 0.10,
        above its still bound).
    ppe_source : str
        Right-hand side of the PPE: ``"density"`` (the paper's eq 7 with the summed number
        density) or ``"continuity"`` (eq 7 with the number density integrated by continuity,
        plus the predicted divergence). Default ``"continuity"``: with ``"density"`` the
        lock exchange goes unstable at every resolution (the truncated support below the
        free surface reads as a density error); see
        :class:`~mfisph.physics.terms.ContinuitySource`. Dummy particles always mirror their
        wall parent's pressure (Shao & Lo 2003); a hydrostatic or a Neumann (Adami et al.
        2012) extrapolation instead leaks at the bed corners of the lock exchange.
    divergence_form : str
        The SPH divergence of the continuity source (its div u* term and the integration of
        n_int). ``"plain"``: sum_b V_b (u_b - u_a) . grad_a W_ab. ``"corrected"``: with the
        kernel gradient correction M_a^-1 grad_a W_ab (Bonet & Lok 1999;
        :func:`~mfisph.physics.operators.corrected_velocity_divergence`), exact for a linear
        velocity on any support (the plain sum is off by the support's disorder, and by about
        half on the free surface); kept plain where M's smallest eigenvalue is under 0.25.
        Default ``"plain"``: the eq-12 Laplacian is not the corrected divergence of the
        gradient, and with the corrected source the pressure gets deep negative noise: still
        tank at dx = 0.01 to 5 s, a deep row clamped in 471 of 1300 steps (5), peak speed 0.40
        against 0.18 m/s; the lock exchange with SPS to 1.1 s -8.6 / -7.4 % against the
        two-layer theory at dx = 0.02 / 0.01 (plain: -5.9 / -4.5 %), a deep clamp in 95 / 168
        steps (4 / 17), 28 / 39 wall-guard events (0 / 0). With ``pressure_gradient =
        volume_symmetric`` and ``free_surface_pressure = extrapolated`` (no local base, whose
        work the projection's dissipation balances) it takes dx = 0.01 from -16.3 to -7.8 %,
        but dx = 0.02 stays at -21.0 % (-21.4) and dx = 0.005 runs -7.2 % with a deep clamp
        in 325 of 507 steps: no convergence towards the theory.
    density_relaxation : float
        Weight of the density-invariant term (1 = the paper's eq 7). Default 1.0.
    wall_density : str
        With the continuity source, what the wall particles' number density does:
        ``"integrated"`` by continuity like the fluid's (the fluid's divergence at the wall
        particle), or ``"rest"``: held at n0, since a wall particle never moves and its volume
        never changes. Default ``"rest"``. Integrated, it drifts by 1-1.5 % in 1 s, and
        through the density term's 1/dt^2 that drift is a pressure source at every wall and
        the main source of the energy the lock exchange created: with the other defaults,
        ``"integrated"`` gives 0.3 / 1.6 / 1.9 % of the released PE at dx = 0.02 / 0.01 /
        0.005 where ``"rest"`` gives 0.00 / 0.00 / 0.84 % (as under ``h_over_dx``). The
        wall guard fires more often with it (dam break at dx = 0.01: 454 corrections
        against 130; the lock exchange at dx = 0.005 to 2.155 s: 14 and 38 in the two runs
        of ``h_over_dx``). ``"summed"``: held at n0 as with ``"rest"``, but the wall rows'
        density term reads their summed number density, compression only (max(n*, n0)), so it
        pushes back a fluid row that settles onto the wall. With ``"rest"`` the bed rows sink
        towards the wall rows (still tank at dx = 0.01: mean bed-row height 0.0037 m at 2 s
        instead of 0.005) and the tank at rest loses potential energy, 5.5 % of what the lock
        exchange releases at dx = 0.01, a sink the energy check does not see; with ``"summed"``
        the bed row holds (0.00475 m), the resting tank keeps its energy within 0.3 %, the wall
        guard fires 1 / 2 / 2 times in the lock exchange at dx = 0.02 / 0.01 / 0.005 (1 / 10 /
        23), and the energy gain the sink hid shows: 1.40 / 2.96 / 3.13 % of the released PE
        (front -5.1 / -6.9 / -0.4 %). Through the pipeline it also halves the ramp's and the
        dam break's wall-guard events, but 10 of the 18 stress runs then fail the 1 % energy
        check and the three layers at rest are 12.1 / 5.0 % off hydrostatic at dx = 0.02 / 0.01
        (2.9 / 0.9 %): not the default (docs/results.md). With the extrapolated surface rows
        and ``force_factor`` 0.15 (the lock exchange with SPS to 2.155 s): the wall guard 3 / 3
        times at dx = 0.02 / 0.01 against 10 / 25, but an energy gain of 2.20 / 3.22 % of the
        released PE against none, front -6.2 / -4.5 %. Inactive with the ``"density"``
        source.
    compression_only : bool
        Keep only the compressive part of the density error, max(n* - n0, 0), in the PPE
        source (as IISPH does). An expanded particle then asks for no suction, which matters
        next to the free surface, where a truncated support (n = 0.995 n0 on the second row)
        would otherwise demand a suction that no displacement can satisfy. Default True.
    pressure_floor : str
        Where a negative solved (gauge) pressure is set to 0: ``"everywhere"`` (no tension,
        as IISPH-type solvers do), ``"near_surface"`` (on the free surface and within one
        support of it, where a truncated support asks for a suction no displacement can
        meet; deeper, the ambient pressure carries a negative gauge pressure) or ``"none"``.
        Default ``"near_surface"``: no deep particle is ever clamped. Every output counts the
        deep rows (neither on the surface nor within one support of it) whose solved
        pressure was negative (``n_deep_negative``, ``n_deep_negative_steps``) and those the
        floor clamped (``n_deep_clamped``, ``n_deep_clamp_steps``; 0 with this default).
        With ``interface_pressure = mean`` the deep clamp was load-bearing at a large density
        ratio (the lock exchange at 10000 / 1000 kg/m3, dx = 0.01, diverged at t = 0.04 s
        with ``"near_surface"``: a period-two oscillation of the interface pressure, the
        correction overshooting by 82 % there); with ``weighted`` it runs to 1 s with either
        floor (``"near_surface"``: 741 steps, deep negative rows in 664, energy gain 0;
        ``"everywhere"``: deep clamps in 670 of 733 steps). With ``weighted``, SPS, to
        1.1 s at dx = 0.02 / 0.01 and to 2.155 s at 0.005: ``"near_surface"`` -4.8 / -5.5 /
        -0.5 % against the two-layer theory, ``"everywhere"`` -4.3 / -5.1 / -0.9 %, energy
        gain 0 in all six; at dx = 0.005 deep negative rows in 194 of 1008 steps, left as
        they are, against 236 of 1006 clamped (docs/results.md). ``"none"``: a free surface
        then holds tension, which water does not: a still-tank surface particle kicked upward
        at 5 m/s (dx = 0.02) lifts its neighbour 2.4 cm above the water line with it (with the
        Dirichlet surface rows 0.2 m), where with the floor none rises
        (``tests/unit/physics/test_terms.py``); so the near-surface floor is the free
        surface's no-tension condition. At the other defaults every run of the stability sweep
        with cfl >= 0.1, the density ratio of 10 (dx = 0.01) and the ramp finish without it,
        with no energy gain and 10-40 % more wall-guard events (the lock exchange with SPS to
        2.155 s at dx = 0.01 / 0.005: -4.3 / -0.7 % against the two-layer theory, with it
        -4.3 / +0.8 %), but at cfl 0.05 the rows under the surface go negative in most steps
        and, unfloored, fling surface particles: +17 % of the released PE at dx = 0.02, a
        particle out of the tank at 0.68 s at dx = 0.01, where with the floor both pass every
        check (docs/stability.md). With the Dirichlet rows the
        lock exchange needed it too, through ``free_surface_threshold``: with 0.9 it gained
        +752 / +105 % of the released PE by 1.1 s at dx = 0.02 / 0.01 (particles just under the
        surface that the fill test leaves unflagged, n*/n0 0.90-0.92, carry an n_int 6-8 %
        below n0, as the density pull acts only beyond a support from the surface, and the
        source asks them for -500 to -1200 Pa from t = 0.11 s on, over the lock, where the
        surface drops), with 0.93 / 0.95 / 0.97 none: -5.7 / -2.6 / -2.6 % at dx = 0.02 and
        -1.8 / -2.4 / -5.1 % at 0.01, 0.95 at dx = 0.005 to 2.155 s +0.6 %, with no energy
        gain in any. Holding n_int at n0 within a support of the surface instead (or only its
        expansion) did not save it: a particle left the tank over the corner at 0.39-0.57 s.
        Inactive in a closed box, whose pressure is levelled to a minimum of 0 (nothing is
        ever negative).
    wall_guard : bool
        Return a fluid particle that ended a step beyond a wall face to the face's side:
        the coordinate that crossed it goes back to its start-of-step value and that
        velocity component to zero, the other is kept (both at a corner), and the event is
        counted (``n_wall_corrections`` in the output). A safety net against leaks;
        default True.
    wall_slip : str
        The velocity the wall and dummy particles carry in the viscous (eq 13) and SPS
        (eq 14-15) sums: ``"at_rest"`` u = 0 (half the shear of a no-slip wall, and the SPS
        strain rate reads the wall's zero velocity); ``"free"`` the kernel-weighted mean of
        their fluid neighbours' velocity with its normal component (about the wall's
        geometric normal) reversed (no shear, no wall strain); ``"no_slip"`` minus that
        mean, u = 0 on the wall face (Adami, Hu & Adams 2012). The pressure step always sees
        the walls at rest. Default ``"free"``: the flows of the paper are at Re ~ 1e5 with
        walls no run resolves, so a wall should exert no shear and add no strain to the SPS
        closure. The whole set of sweeps (``snakemake -j2 all stress validate gallery spread
        budget surface`` from emptied result folders, free against at rest): lock exchange
        -8.2 / -3.8 / -0.3 % at dx = 0.02 / 0.01 / 0.005 (-8.2 / -2.3 / +0.3 %), the spread's
        medians -9.1 / -3.2 / -0.2 % (-7.8 / -2.2 / -0.6 %), under the lid -11.8 / -0.5 / +1.9
        % with a range at dx = 0.01 of 1.8 points (6.5), no energy gain in any run, the wall
        guard 13 / 11 / 22 times (11 / 28 / 28); nu_t at 1.08 s (dx = 0.01) peaks in the flow,
        26.5 nu at x = 0.26 m, instead of on the end wall (33.5 nu at x = 0.001 m), its median
        within 2 cm of a wall 1.5 nu (4.1); the energy budget to 1 s changes by -7.7 / -3.0 / -0.6 %
        of the released PE (-8.3 / -5.1 / -1.5 %), the internal seiche damps 15.3 / 8.5 % per
        half period at dx = 0.01 / 0.005 (17.8 / 9.0), the standing wave and the dam break as
        before, the ramp's wall guard 141 times (158), its intrusion 0.269 m/s (0.273), the
        20 s stratified tank's fastest particle at the end 0.035 m/s (0.047) (``docs/results.md``).
    shifting : float
        Particle-shifting coefficient A of Lind et al. (2012), dr = -A h |u|_max dt grad C, with
        the normal component removed at the free surface and at fluid-fluid interfaces, the
        PPE source's density moved with the particles (n + dr . grad n); 0 switches it off (the
        paper has none). Default 0.0. With the weighted pair pressure, the near-surface floor
        and the Dirichlet surface rows (``force_factor`` 0.1) it creates no energy but slows
        the front and does not quiet still water enough: lock exchange with SPS to 1.1 s at
        dx = 0.02 / 0.01, A = 1 -7.3 / -6.6 %, A = 2 -6.4 / -6.3 % against the two-layer
        theory (off: -4.8 / -5.5 %, all with no energy gain), A = 5 diverges at dx = 0.01
        (t = 0.37 s); the still tank at dx = 0.01 to 5 s keeps a median speed of 0.0076 /
        0.0079 / 0.0087 m/s below three rows of the surface at the end with A = 2 / 5 / 10
        (off: 0.0114), its peak over the run 0.130 / 0.132 / 0.184 m/s (off: 0.122). With
        ``pressure_gradient = volume_symmetric`` A = 5 brings that median to 0.0049 m/s,
        but the front runs -12.2 % at dx = 0.02 and dx = 0.01 diverges at 0.23 s
        (``mfisph run config/scenes/lock_exchange.yaml --dx D --turbulence on --t-end 1.1
        --set shifting=A``; ``mfisph run config/scenes/still_tank.yaml --dx 0.01 --t-end 5
        --set shifting=A``).
    c_i : float
        Yoshizawa constant for the SPS turbulent kinetic energy K = C_I dx^2 |S|^2 in eq 14
        (SPHysics value, the code the paper cites). Default 0.0066.
    initial_jitter : float
        Displace every fluid particle at t = 0 by a uniform random amount up to this fraction
        of dx in x and y (seeded, so runs stay reproducible); for stress tests. Default 0.
    max_speed : float
        A particle faster than this (m/s) means the run has diverged. Default 20.
    """

    kernel: str = "wendland_c2"
    h_over_dx: float = 1.5
    cfl: float = 0.3
    visc_factor: float = 0.125
    force_factor: float = 0.15
    dt_max: float = 0.01
    step_landing: str = "even"
    dt_min: float = 1e-7
    free_surface_threshold: float = 0.9
    free_surface_detection: str = "fill"
    wall_surface: str = "dry"
    interface_tolerance: float = 0.1
    ppe_solver: str = "amg"
    ppe_rtol: float = 1e-6
    ppe_maxiter: int = 200
    ppe_amg_theta: float = 0.1
    ppe_amg_prolongation: str = "filtered"
    ppe_amg_restriction: str = "transpose"
    ppe_rebuild_every: int = 20
    ppe_row_order: str = "cells"
    ppe_system: str = "mirrored"
    wall_layers: int = 0
    projection: str = "compact"
    pressure_gradient: str = "local_symmetric"
    interface_pressure: str = "weighted"
    surface_gradient: str = "bulk"
    free_surface_pressure: str = "extrapolated"
    density_reinit: float = 0.02
    density_reinit_target: str = "moved"
    density_timescale: str = "body_force"
    position_update: str = "central"
    ppe_source: str = "continuity"
    divergence_form: str = "plain"
    density_relaxation: float = 1.0
    wall_density: str = "rest"
    compression_only: bool = True
    pressure_floor: str = "near_surface"
    wall_guard: bool = True
    wall_slip: str = "free"
    shifting: float = 0.0
    c_i: float = 0.0066
    initial_jitter: float = 0.0
    max_speed: float = 20.0

    def replace(self, **changes) -> Numerics:
        """Return a copy with ``changes`` applied (unknown names raise ``TypeError``)."""
        return dataclasses.replace(self, **changes)

    def as_attrs(self, prefix: str = "numerics_", free_surface: bool = True,
                 fluids: int = 2) -> dict:
        """The resolved parameters as flat NetCDF global attributes -- only those that act:
        a setting with no effect in this configuration is left out rather than claimed."""
        off = self.inactive(free_surface, fluids)
        return {prefix + f.name: getattr(self, f.name) for f in fields(self)
                if f.name not in off}

    def inactive(self, free_surface: bool = True, fluids: int = 2) -> set:
        """Names of the settings that have no effect under the others (and, with
        ``free_surface`` False, in a closed box; with one of ``fluids``, at interfaces)."""
        off = set() if free_surface else {"surface_gradient", "free_surface_pressure",
                                          "pressure_floor", "free_surface_threshold",
                                          "free_surface_detection", "wall_surface"}
        if self.free_surface_detection == "scan" and self.wall_surface == "dry":
            off.add("free_surface_threshold")
        if self.free_surface_pressure == "extrapolated":
            off.add("surface_gradient")
        if self.pressure_gradient == "difference" or fluids < 2:
            off.add("interface_pressure")
        if self.ppe_source != "density":
            off.add("compression_only")
        else:
            off.update({"density_reinit", "density_reinit_target", "wall_density",
                        "divergence_form"})
        if self.density_reinit == 0.0:
            off.add("density_reinit_target")
        if self.projection == "exact":
            off.update({"ppe_solver", "ppe_rtol", "ppe_maxiter", "ppe_amg_theta",
                        "ppe_amg_prolongation", "ppe_amg_restriction", "ppe_row_order",
                        "ppe_rebuild_every", "ppe_system", "pressure_gradient",
                        "pressure_floor",
                        "interface_pressure",
                        "wall_density", "surface_gradient", "free_surface_pressure"})
        elif self.ppe_solver != "amg":
            off.update({"ppe_rebuild_every", "ppe_rtol", "ppe_maxiter", "ppe_amg_theta",
                        "ppe_amg_prolongation", "ppe_amg_restriction", "ppe_row_order"})
        if self.ppe_system == "symmetric":
            off.add("ppe_amg_restriction")  # CG needs the symmetric hierarchy: always P^T
        return off


CHOICES = {
    "kernel": ("wendland_c2", "cubic_spline"),
    "ppe_solver": ("amg", "direct"),
    "ppe_amg_prolongation": ("filtered", "full"),
    "ppe_amg_restriction": ("transpose", "adjoint"),
    "ppe_row_order": ("cells", "particle"),
    "ppe_system": ("mirrored", "symmetric"),
    "ppe_source": ("continuity", "density"),
    "divergence_form": ("plain", "corrected"),
    "density_reinit_target": ("predicted", "moved"),
    "density_timescale": ("step", "body_force"),
    "step_landing": ("even", "last"),
    "position_update": ("central", "projected"),
    "projection": ("compact", "exact"),
    "pressure_gradient": ("local_symmetric", "volume_symmetric", "difference"),
    "interface_pressure": ("mean", "weighted"),
    "surface_gradient": ("bulk", "renormalised"),
    "free_surface_pressure": ("dirichlet", "extrapolated"),
    "pressure_floor": ("everywhere", "near_surface", "none"),
    "free_surface_detection": ("fill", "scan"),
    "wall_surface": ("fill", "dry"),
    "wall_density": ("integrated", "rest", "summed"),
    "wall_slip": ("at_rest", "free", "no_slip"),
}

NU_WATER = 1.0e-6
"""Laminar kinematic viscosity of water, m^2/s (used to normalise nu_t, paper Fig 4)."""

SMAGORINSKY_CS = 0.1
"""Smagorinsky constant C_s of the SPS closure (paper eq 15: 0.1; the paper found no tangible
difference between 0.1 and 0.2). A scene's ``turbulence: {cs}`` overrides it."""
