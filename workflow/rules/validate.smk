# Validation across the parameter space (`snakemake -j2 validate`): the dense-front Froude
# number of full-depth lock releases against the two-layer theory, sweeping the heavy density
# and the lock length (config `validate:`). Every run must finish: a diverging run fails the
# target, as it should.
rule validate_run:
    conda:
        "../envs/mfisph.yaml"
    input:
        scene=lambda w: f"config/scenes/{VAL_CASES[w.case][0]}.yaml",
    output:
        f"{RES}/validate/{{case}}.nc",
    log:
        f"{RES}/logs/validate/{{case}}.log",
    params:
        rho=lambda w: VAL_CASES[w.case][1],
        dx=VAL.get("dx", 0.01),
        t_end=VAL.get("t_end", 1.2),
    threads: 1
    shell:
        "NUMBA_NUM_THREADS={threads} mfisph run {input.scene} --dx {params.dx} "
        "--t-end {params.t_end} --density heavy={params.rho} --out {output} --overwrite "
        "--progress on 2> {log}"


rule validate:
    conda:
        "../envs/mfisph.yaml"
    input:
        expand(f"{RES}/validate/{{case}}.nc", case=VAL_CASES),
    output:
        table=f"{RES}/validate/froude.csv",
        plot=report(f"{RES}/validate/froude.png", caption="../report/validate.rst",
                    category="Fast and accurate"),
    log:
        f"{RES}/logs/validate.log",
    shell:
        "mfisph validate {input} --table {output.table} --plot {output.plot} > {log} 2>&1"


# How much one run's head speed means (`snakemake -j2 spread`): each scene of config `spread:`
# (the lock exchange, free surface and lid) with SPS at each resolution, once per output
# interval; only the steps that land on output times differ between the runs of one scene and
# resolution (mfisph/studies/spread.py).
rule spread_run:
    conda:
        "../envs/mfisph.yaml"
    input:
        scene=lambda w: f"config/scenes/{SPR_CASES[w.case][0]}.yaml",
    output:
        f"{RES}/spread/{{case}}.nc",
    log:
        f"{RES}/logs/spread/{{case}}.log",
    params:
        dx=lambda w: SPR_CASES[w.case][1],
        interval=lambda w: SPR_CASES[w.case][2],
        t_end=SPR.get("t_end", 1.1),
    threads: 1
    shell:
        "NUMBA_NUM_THREADS={threads} mfisph run {input.scene} --dx {params.dx} "
        "--turbulence on --t-end {params.t_end} --output-interval {params.interval} "
        "--out {output} --overwrite --progress on 2> {log}"


rule spread:
    conda:
        "../envs/mfisph.yaml"
    input:
        expand(f"{RES}/spread/{{case}}.nc", case=SPR_CASES),
    output:
        table=f"{RES}/spread/head_speed_spread.csv",
        plot=report(f"{RES}/spread/head_speed_spread.png", caption="../report/spread.rst",
                    category="Fast and accurate"),
    log:
        f"{RES}/logs/spread.log",
    shell:
        "mfisph spread {input} --table {output.table} --plot {output.plot} > {log} 2>&1"
