# Stability envelope: `snakemake -j2 stress`. A diverging run is a result here, not a
# pipeline failure: `mfisph run --allow-divergence` records the outcome in a status file and
# keeps whatever the run reached in its .partial.
rule stress_run:
    conda:
        "../envs/mfisph.yaml"
    input:
        scene=lambda w: f"config/scenes/{CASES[w.case][0]}.yaml",
    output:
        f"{RES}/stress/{{case}}.status.json",
    log:
        f"{RES}/logs/stress/{{case}}.log",
    params:
        dx=lambda w: CASES[w.case][1],
        extra=lambda w: CASES[w.case][2],
        t_end=lambda w: CASES[w.case][3],
        out=lambda w: f"{RES}/stress/{w.case}.nc",
    threads: 1
    shell:
        "NUMBA_NUM_THREADS={threads} mfisph run {input.scene} --dx {params.dx} "
        "--t-end {params.t_end} {params.extra} --out {params.out} --overwrite --no-resume "
        "--progress on --allow-divergence {output} 2> {log}"


rule stress:
    conda:
        "../envs/mfisph.yaml"
    input:
        expand(f"{RES}/stress/{{case}}.status.json", case=CASES),
    output:
        table=f"{RES}/stress/stability.csv",
        plot=report(f"{RES}/stress/stability_map.png", caption="../report/stability.rst",
                    category="Fast and accurate"),
    log:
        f"{RES}/logs/stress.log",
    params:
        runs=" ".join(f"{RES}/stress/{c}.nc" for c in CASES),
        still=" ".join(f"{RES}/stress/{c}.nc" for c in STILL_CASES),
    shell:
        "mfisph stress {params.runs} --still {params.still} --table {output.table} "
        "--plot {output.plot} 2> {log}"
