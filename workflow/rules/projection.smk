# The compact PPE against the exact projection (`snakemake -j2 projection`): each scene of config
# `projection:` at each resolution, once per projection, everything else at the defaults
# (mfisph/studies/projection.py). A run that diverges is a result: `--allow-divergence` records
# it and the table says where it stopped.


rule projection_run:
    conda:
        "../envs/mfisph.yaml"
    input:
        scene=lambda w: f"config/scenes/{PRJ_CASES[w.case][0]}.yaml",
    output:
        f"{RES}/projection/{{case}}.status.json",
    log:
        f"{RES}/logs/projection/{{case}}.log",
    params:
        dx=lambda w: PRJ_CASES[w.case][1],
        projection=lambda w: PRJ_CASES[w.case][2],
        t_end=lambda w: (f"--t-end {PRJ['t_end'][PRJ_CASES[w.case][0]]}"
                         if PRJ_CASES[w.case][0] in PRJ.get("t_end", {}) else ""),
        out=lambda w: f"{RES}/projection/{w.case}.nc",
    threads: 1
    shell:
        "NUMBA_NUM_THREADS={threads} mfisph run {input.scene} --dx {params.dx} {params.t_end} "
        "--set projection={params.projection} --out {params.out} --overwrite --no-resume "
        "--progress on --allow-divergence {output} 2> {log}"


rule projection:
    conda:
        "../envs/mfisph.yaml"
    input:
        expand(f"{RES}/projection/{{case}}.status.json", case=PRJ_CASES),
    output:
        table=f"{RES}/projection/projection.csv",
        plot=report(f"{RES}/projection/projection.png", caption="../report/projection.rst",
                    category="Fast and accurate"),
    log:
        f"{RES}/logs/projection.log",
    params:
        runs=" ".join(f"{RES}/projection/{c}.nc" for c in PRJ_CASES),
        still=" ".join(PRJ.get("still", [])),
    shell:
        "mfisph projection {params.runs} --still {params.still} --table {output.table} "
        "--plot {output.plot} > {log} 2>&1"
