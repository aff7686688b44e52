rule simulate:
    """One solver run (scene x dx x turbulence) -> CF trajectory NetCDF.

    A killed job leaves <out>.partial and a checkpoint; rerunning `snakemake` (which marks the
    output incomplete and reschedules it) resumes from the checkpoint.
    """
    conda:
        "../envs/mfisph.yaml"
    input:
        scene=scene_of,
    output:
        f"{RES}/runs/{{run}}.nc",
    log:
        f"{RES}/logs/simulate/{{run}}.log",
    wildcard_constraints:
        run="[A-Za-z0-9_.-]+",
    params:
        dx=lambda w: RUNS[w.run]["dx"],
        turbulence=lambda w: RUNS[w.run]["turbulence"],
        t_end=lambda w: (f"--t-end {RUNS[w.run]['t_end']}" if "t_end" in RUNS[w.run] else ""),
    threads: 1
    # the longest runs first, so that the short ones and the analysis fill the other core
    priority: lambda w: run_work(w.run)
    resources:
        mem_mb=2000,
        runtime=lambda w: run_minutes(w.run),
    shell:
        "NUMBA_NUM_THREADS={threads} mfisph run {input.scene} --dx {params.dx} "
        "--turbulence {params.turbulence} {params.t_end} --out {output} "
        "--progress on 2> {log}"


rule warm_up:
    """One half of the step's Numba kernels compiled into the cache, the two halves side by
    side before the runs, which then load them (mfisph.simulation.warmup; options off the
    default path still compile in their first run)."""
    conda:
        "../envs/mfisph.yaml"
    output:
        f"{RES}/warm_up/{{part}}.json",
    log:
        f"{RES}/logs/warm_up/{{part}}.log",
    wildcard_constraints:
        part="solver|step",
    threads: 1
    priority: 1000000
    shell:
        "NUMBA_NUM_THREADS={threads} mfisph warm-up {wildcards.part} --report {output} 2> {log}"

