# Where the lock exchange's energy goes (`snakemake -j2 budget`): the scene of config `budget:` at
# each resolution with the per-step energy budget (`mfisph run --energy-budget`), summed and
# plotted by mfisph/studies/budget.py. A budget must hold every step, so a run starts afresh.


rule budget_run:
    conda:
        "../envs/mfisph.yaml"
    input:
        scene=lambda w: f"config/scenes/{BUD['scene']}.yaml",
    output:
        traj=f"{RES}/budget/{{name}}.nc",
        budget=f"{RES}/budget/{{name}}.budget.csv",
    log:
        f"{RES}/logs/budget/{{name}}.log",
    wildcard_constraints:
        name="[A-Za-z0-9_.-]+",
    params:
        dx=lambda w: BUD_CASES[w.name],
        t_end=BUD.get("t_end", 1.0),
    threads: 1
    shell:
        "NUMBA_NUM_THREADS={threads} mfisph run {input.scene} --dx {params.dx} --turbulence on "
        "--t-end {params.t_end} --out {output.traj} --energy-budget {output.budget} "
        "--overwrite --no-resume --progress on 2> {log}"


rule budget:
    conda:
        "../envs/mfisph.yaml"
    input:
        expand(f"{RES}/budget/{{name}}.nc", name=BUD_CASES),
    output:
        table=f"{RES}/budget/budget.csv",
        plot=report(f"{RES}/budget/budget.png", caption="../report/budget.rst",
                    category="Fast and accurate"),
    log:
        f"{RES}/logs/budget.log",
    params:
        settle=BUD.get("settle", 0.1),
    shell:
        "mfisph budget {input} --settle {params.settle} --table {output.table} "
        "--plot {output.plot} > {log} 2>&1"
