# Run time against error: `snakemake -j2 benchmark`.
rule bench_run:
    conda:
        "../envs/mfisph.yaml"
    input:
        scene="config/scenes/lock_exchange.yaml",
    output:
        f"{RES}/bench/runs/le_dx{{dx}}_cfl{{cfl}}_tol{{tol}}.status.json",
    log:
        f"{RES}/logs/bench/le_dx{{dx}}_cfl{{cfl}}_tol{{tol}}.log",
    params:
        out=lambda w: f"{RES}/bench/runs/le_dx{w.dx}_cfl{w.cfl}_tol{w.tol}.nc",
        t_end=lambda w: (f"--t-end {RUNS[MAIN_LE[min(MAIN_LE)]]['t_end']}"
                         if "t_end" in RUNS[MAIN_LE[min(MAIN_LE)]] else ""),
    threads: 1
    resources:
        mem_mb=2000,
    shell:
        "NUMBA_NUM_THREADS={threads} mfisph run {input.scene} --dx {wildcards.dx} "
        "--turbulence on {params.t_end} --set cfl={wildcards.cfl} "
        "--set ppe_rtol={wildcards.tol} --out {params.out} --overwrite --no-resume "
        "--progress on --allow-divergence {output} 2> {log}"


rule benchmark:
    """Run time against error: table, Pareto plot, observed order; plus skip savings."""
    conda:
        "../envs/mfisph.yaml"
    input:
        runs=bench_files(),
        reference=traj(MAIN_LE[min(MAIN_LE)]),
        skip=f"{RES}/benchmark/skip_savings.csv",
        scaling=expand(f"{RES}/benchmark/scaling_{{t}}thread.csv", t=[1, 2]),
        ppe=f"{RES}/benchmark/ppe_routes.csv",
        ppe_settings=f"{RES}/benchmark/ppe_amg_settings.csv",
        threads=f"{RES}/benchmark/thread_speedup.csv",
        row_order=f"{RES}/benchmark/row_order_speed.csv",
    output:
        table=f"{RES}/benchmark/runtime_vs_error.csv",
        plot=report(f"{RES}/benchmark/pareto.png", caption="../report/pareto.rst",
                    category="Fast and accurate"),
        summary=f"{RES}/benchmark/summary.json",
    log:
        f"{RES}/logs/benchmark.log",
    params:
        runs=lambda w, input: bench_paths(input.runs),
        times=" ".join(map(str, times_of(MAIN_LE[min(MAIN_LE)]))),
    shell:
        "mfisph bench {params.runs} --reference {input.reference} --times {params.times} "
        "--table {output.table} --plot {output.plot} --summary {output.summary} 2> {log}"


rule skip_savings:
    """What skipping unneeded terms saves per step (median of 3 runs each)."""
    conda:
        "../envs/mfisph.yaml"
    input:
        expand("config/scenes/{s}.yaml", s=["lock_exchange", "still_tank", "stratified_rest"]),
    output:
        f"{RES}/benchmark/skip_savings.csv",
    log:
        f"{RES}/logs/skip_savings.log",
    threads: 2
    shell:
        "mfisph skip-bench --out {output} 2> {log}"


rule scaling:
    """Per-step cost against particle count (medians of 3 blocks of steps), per thread count."""
    conda:
        "../envs/mfisph.yaml"
    input:
        scene="config/scenes/lock_exchange.yaml",
    output:
        table=f"{RES}/benchmark/scaling_{{nthreads}}thread.csv",
        plot=report(f"{RES}/benchmark/scaling_{{nthreads}}thread.png",
                    caption="../report/scaling.rst", category="Fast and accurate"),
    log:
        f"{RES}/logs/scaling_{{nthreads}}thread.log",
    params:
        dx=" ".join(map(str, BENCH.get("scaling_dx", [0.01, 0.005]))),
        steps=BENCH.get("scaling_steps", 40),
    threads: lambda w: int(w.nthreads)
    resources:
        mem_mb=6000,
    shell:
        "NUMBA_NUM_THREADS={threads} mfisph scaling {input.scene} --dx {params.dx} "
        "--steps {params.steps} --out {output.table} --plot {output.plot} > {log} 2>&1"


rule thread_speedup:
    """One thread against two, per phase, in blocks alternating inside one process (the
    machine's drift between processes is larger than the ratio)."""
    conda:
        "../envs/mfisph.yaml"
    input:
        scene="config/scenes/lock_exchange.yaml",
    output:
        f"{RES}/benchmark/thread_speedup.csv",
    log:
        f"{RES}/logs/thread_speedup.log",
    params:
        dx=BENCH.get("threads_dx", 0.005),
        steps=BENCH.get("threads_steps", 20),
    threads: 2
    resources:
        mem_mb=3000,
    shell:
        "NUMBA_NUM_THREADS={threads} mfisph thread-speedup {input.scene} --dx {params.dx} "
        "--steps {params.steps} --out {output} > {log} 2>&1"


rule row_order_speed:
    """The PPE's row orders (``ppe_row_order``) per phase, in blocks alternating inside one
    process from one state of the lock exchange."""
    conda:
        "../envs/mfisph.yaml"
    input:
        scene="config/scenes/lock_exchange.yaml",
    output:
        f"{RES}/benchmark/row_order_speed.csv",
    log:
        f"{RES}/logs/row_order_speed.log",
    params:
        dx=BENCH.get("setting_dx", 0.005),
        t_start=BENCH.get("setting_t_start", 1.0),
        steps=BENCH.get("threads_steps", 20),
    threads: 2
    resources:
        mem_mb=3000,
    shell:
        "NUMBA_NUM_THREADS={threads} mfisph setting-speed {input.scene} --setting ppe_row_order "
        "--dx {params.dx} --t-start {params.t_start} --steps {params.steps} --out {output} "
        "> {log} 2>&1"


rule ppe_routes:
    """PPE solver routes (production AMG-BiCGSTAB, CG on the symmetric form, a reused sparse
    factorisation, an extrapolated start) timed on consecutive systems of one run, and AMG
    settings compared on the same systems."""
    conda:
        "../envs/mfisph.yaml"
    input:
        scene="config/scenes/lock_exchange.yaml",
    output:
        routes=f"{RES}/benchmark/ppe_routes.csv",
        settings=f"{RES}/benchmark/ppe_amg_settings.csv",
    log:
        f"{RES}/logs/ppe_routes.log",
    params:
        dx=BENCH.get("ppe_dx", 0.005),
        t=BENCH.get("ppe_t_capture", 0.5),
        n=BENCH.get("ppe_systems", 20),
    threads: 2
    resources:
        mem_mb=3000,
    shell:
        "NUMBA_NUM_THREADS={threads} mfisph ppe-bench {input.scene} --dx {params.dx} "
        "--t-capture {params.t} --systems {params.n} --out {output.routes} "
        "--settings {output.settings} > {log} 2>&1"


rule timing:
    """Whole-process wall time of the finest lock exchange: the median of repeated runs, one
    after another on every core the rule asks for (so nothing else runs beside them)."""
    conda:
        "../envs/mfisph.yaml"
    input:
        scene="config/scenes/lock_exchange.yaml",
    output:
        f"{RES}/benchmark/wallclock.csv",
    log:
        f"{RES}/logs/wallclock.log",
    params:
        dx=BENCH.get("timing_dx", 0.005),
        repeats=BENCH.get("timing_repeats", 3),
        t_end=lambda w: (f"--t-end {RUNS[MAIN_LE[min(MAIN_LE)]]['t_end']}"
                         if "t_end" in RUNS[MAIN_LE[min(MAIN_LE)]] else ""),
    threads: BENCH.get("timing_threads", 2)
    resources:
        mem_mb=2000,
    shell:
        "mfisph wallclock {input.scene} --dx {params.dx} --turbulence on {params.t_end} "
        "--threads {threads} --repeats {params.repeats} --out {output} > {log} 2>&1"
