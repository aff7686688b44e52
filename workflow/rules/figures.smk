F = f"{RES}/figures"
LOGF = f"{RES}/logs/figures"
LT = times_of(FIG["reference"])
RT = times_of(FIG["ramp"])


rule fig1:
    conda:
        "../envs/mfisph.yaml"
    input:
        expand(f"{RES}/profiles/{{run}}.nc", run=FIG["resolutions"]),
    output:
        report(f"{F}/fig1_interface_profiles.png", caption="../report/fig1.rst",
               category="Lock exchange"),
    log:
        f"{LOGF}/fig1.log",
    params:
        t=" ".join(map(str, LT)),
    shell:
        "mfisph figure fig1 {input} --times {params.t} --out {output} 2> {log}"


rule fig2:
    conda:
        "../envs/mfisph.yaml"
    input:
        expand(f"{RES}/fields/{{run}}.nc", run=FIG["resolutions"]),
    output:
        report(f"{F}/fig2_velocity_fields.png", caption="../report/fig2.rst",
               category="Lock exchange"),
    log:
        f"{LOGF}/fig2.log",
    params:
        t=" ".join(map(str, LT)),
    shell:
        "mfisph figure fig2 {input} --times {params.t} --out {output} 2> {log}"


rule fig3:
    conda:
        "../envs/mfisph.yaml"
    input:
        fields=f"{RES}/fields/{FIG['reference']}.nc",
        prof=f"{RES}/profiles/{FIG['reference']}.nc",
    output:
        report(f"{F}/fig3_pressure.png", caption="../report/fig3.rst", category="Lock exchange"),
    log:
        f"{LOGF}/fig3.log",
    params:
        t=" ".join(map(str, LT)),
    shell:
        "mfisph figure fig3 {input.fields} {input.prof} --times {params.t} --out {output} 2> {log}"


rule fig4:
    conda:
        "../envs/mfisph.yaml"
    input:
        fields=f"{RES}/fields/{FIG['reference']}.nc",
        prof=f"{RES}/profiles/{FIG['reference']}.nc",
    output:
        report(f"{F}/fig4_eddy_viscosity.png", caption="../report/fig4.rst",
               category="Lock exchange"),
    log:
        f"{LOGF}/fig4.log",
    params:
        t=" ".join(map(str, LT)),
    shell:
        "mfisph figure fig4 {input.fields} {input.prof} --times {params.t} --out {output} 2> {log}"


rule fig5:
    conda:
        "../envs/mfisph.yaml"
    input:
        off=traj(FIG["no_turbulence"]),
        prof=f"{RES}/profiles/{FIG['reference']}.nc",
    output:
        report(f"{F}/fig5_no_turbulence.png", caption="../report/fig5.rst",
               category="Lock exchange"),
    log:
        f"{LOGF}/fig5.log",
    params:
        t=" ".join(map(str, LT)),
    shell:
        "mfisph figure fig5 {input.off} {input.prof} --times {params.t} --out {output} 2> {log}"


rule fig6:
    conda:
        "../envs/mfisph.yaml"
    input:
        traj(FIG["ramp"]),
    output:
        report(f"{F}/fig6_ramp_setup.png", caption="../report/fig6.rst", category="Ramp"),
    log:
        f"{LOGF}/fig6.log",
    shell:
        "mfisph figure fig6 {input} --out {output} 2> {log}"


rule fig7:
    conda:
        "../envs/mfisph.yaml"
    input:
        traj(FIG["ramp"]),
    output:
        report(f"{F}/fig7_ramp_snapshots.png", caption="../report/fig7.rst", category="Ramp"),
    log:
        f"{LOGF}/fig7.log",
    params:
        t=" ".join(map(str, RT)),
    shell:
        "mfisph figure fig7 {input} --times {params.t} --out {output} 2> {log}"


rule fig8:
    conda:
        "../envs/mfisph.yaml"
    input:
        f"{RES}/fields/{FIG['ramp']}.nc",
    output:
        report(f"{F}/fig8_ramp_velocity.png", caption="../report/fig8.rst", category="Ramp"),
    log:
        f"{LOGF}/fig8.log",
    params:
        t=" ".join(map(str, RT)),
    shell:
        "mfisph figure fig8 {input} --times {params.t} --out {output} 2> {log}"


rule front_figure:
    conda:
        "../envs/mfisph.yaml"
    input:
        expand(f"{RES}/front/{{run}}.nc",
               run=[r for r in RUNS if RUNS[r]["scene"] == "lock_exchange"]),
    output:
        report(f"{F}/front_position.png", caption="../report/front.rst",
               category="Beyond the paper"),
    log:
        f"{LOGF}/front.log",
    shell:
        "mfisph figure front {input} --out {output} 2> {log}"


rule energy_figure:
    conda:
        "../envs/mfisph.yaml"
    input:
        expand(f"{RES}/energy/{{run}}.nc", run=FIG["resolutions"]),
    output:
        report(f"{F}/energy_budget.png", caption="../report/energy.rst",
               category="Beyond the paper"),
    log:
        f"{LOGF}/energy.log",
    shell:
        "mfisph figure energy {input} --out {output} 2> {log}"


rule animation:
    conda:
        "../envs/mfisph.yaml"
    input:
        traj(FIG["reference"]),
    output:
        report(f"{F}/lock_exchange.gif", caption="../report/animation.rst",
               category="Beyond the paper"),
    log:
        f"{LOGF}/animation.log",
    shell:
        "mfisph figure animation {input} --out {output} 2> {log}"
