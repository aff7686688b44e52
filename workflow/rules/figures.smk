F = f"{RES}/figures"
LOGF = f"{RES}/logs/figures"
LT = times_of(FIG["reference"])
RT = times_of(FIG["ramp"])
REF = FIG["reference"]
LOCK_RUNS = [r for r in RUNS if RUNS[r]["scene"] == "lock_exchange"]

# One table for every figure rule: rule name -> (`mfisph figure` kind, output file, report
# category, caption, inputs in the order the command takes them, snapshot times or None).
FIGURES = {
    "fig1": ("fig1", "fig1_interface_profiles.png", "Lock exchange", "fig1",
             expand(f"{RES}/profiles/{{run}}.nc", run=FIG["resolutions"]), LT),
    "fig2": ("fig2", "fig2_velocity_fields.png", "Lock exchange", "fig2",
             expand(f"{RES}/fields/{{run}}.nc", run=FIG["resolutions"]), LT),
    "fig3": ("fig3", "fig3_pressure.png", "Lock exchange", "fig3",
             [f"{RES}/fields/{REF}.nc", f"{RES}/profiles/{REF}.nc"], LT),
    "fig4": ("fig4", "fig4_eddy_viscosity.png", "Lock exchange", "fig4",
             [f"{RES}/fields/{REF}.nc", f"{RES}/profiles/{REF}.nc"], LT),
    "fig5": ("fig5", "fig5_no_turbulence.png", "Lock exchange", "fig5",
             [traj(FIG["no_turbulence"]), f"{RES}/profiles/{REF}.nc"], LT),
    "fig6": ("fig6", "fig6_ramp_setup.png", "Ramp", "fig6", [traj(FIG["ramp"])], None),
    "fig7": ("fig7", "fig7_ramp_snapshots.png", "Ramp", "fig7", [traj(FIG["ramp"])], RT),
    "fig8": ("fig8", "fig8_ramp_velocity.png", "Ramp", "fig8",
             [f"{RES}/fields/{FIG['ramp']}.nc"], RT),
    "front_figure": ("front", "front_position.png", "Beyond the paper", "front",
                     expand(f"{RES}/front/{{run}}.nc", run=LOCK_RUNS), None),
    "energy_figure": ("energy", "energy_budget.png", "Beyond the paper", "energy",
                      expand(f"{RES}/energy/{{run}}.nc", run=FIG["resolutions"]), None),
    "animation": ("animation", "lock_exchange.gif", "Beyond the paper", "animation",
                  [traj(REF)], None),
}


for _name, (_kind, _file, _category, _caption, _inputs, _times) in FIGURES.items():

    rule:
        name:
            _name
        conda:
            "../envs/mfisph.yaml"
        input:
            _inputs,
        output:
            report(f"{F}/{_file}", caption=f"../report/{_caption}.rst", category=_category),
        log:
            f"{LOGF}/{_caption}.log",
        params:
            kind=_kind,
            times="" if _times is None else "--times " + " ".join(map(str, _times)),
        shell:
            "mfisph figure {params.kind} {input} {params.times} --out {output} 2> {log}"
