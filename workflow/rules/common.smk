import math


def run_cfg(wildcards):
    return RUNS[wildcards.run]


def traj(run):
    return f"{RES}/runs/{run}.nc"


def run_threads(run):
    return 1


def run_minutes(run):
    """Runtime bound, minutes: ~5e4 particle-steps/s on one thread (measured at dx = 0.01
    and 0.005 with the other core busy), x3 margin; steps ~ 1/dx, particles ~ 1/dx^2."""
    r = RUNS[run]
    scale = (0.01 / r["dx"]) ** 3
    return max(2, int(math.ceil(3 * scale * (r.get("t_end", 3.4) / 2.155))))


def figures_all():
    names = ["fig1_interface_profiles", "fig2_velocity_fields", "fig3_pressure",
             "fig4_eddy_viscosity", "fig5_no_turbulence", "fig6_ramp_setup",
             "fig7_ramp_snapshots", "fig8_ramp_velocity", "front_position", "energy_budget"]
    return [f"{RES}/figures/{n}.png" for n in names] + [f"{RES}/figures/lock_exchange.gif"]
