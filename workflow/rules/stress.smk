# Stability envelope (issue 4): `snakemake -j2 stress`. A diverging run is a result here, not
# a pipeline failure: each job records whatever it reached and a marker file.
STRESS = config.get("stress", {})


def stress_cases():
    cases = {}
    for dx in STRESS.get("cfl_dx", []):
        for c in STRESS.get("cfl", []):
            cases[f"cfl_dx{dx}_c{c}"] = ("lock_exchange", dx, f"--set cfl={c}",
                                         STRESS.get("t_end", 1.0))
    for rho in STRESS.get("heavy_density", []):
        cases[f"ratio_{rho}"] = ("lock_exchange", STRESS.get("dx", 0.02),
                                 f"--density heavy={rho}", STRESS.get("t_end", 1.0))
    for j in STRESS.get("jitter", []):
        cases[f"jitter_{j}"] = ("lock_exchange", STRESS.get("dx", 0.02),
                                f"--set initial_jitter={j}", STRESS.get("t_end", 1.0))
    if STRESS.get("long_t_end"):
        cases["long_lock"] = ("lock_exchange", STRESS.get("dx", 0.02), "",
                              STRESS["long_t_end"])
        cases["long_stratified"] = ("stratified_rest", STRESS.get("dx", 0.02), "",
                                    STRESS["long_t_end"])
    return cases


CASES = stress_cases()


rule stress_run:
    input:
        scene=lambda w: f"config/scenes/{CASES[w.case][0]}.yaml",
    output:
        touch(f"{RES}/stress/{{case}}.done"),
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
        "--progress on 2> {log} || true"


rule stress:
    input:
        expand(f"{RES}/stress/{{case}}.done", case=CASES),
    output:
        table=f"{RES}/stress/stability.csv",
        plot=report(f"{RES}/stress/stability_map.png", caption="../report/stability.rst",
                    category="Fast and accurate"),
    log:
        f"{RES}/logs/stress.log",
    params:
        runs=" ".join(f"{RES}/stress/{c}.nc" for c in CASES),
    shell:
        "mfisph stress {params.runs} --table {output.table} --plot {output.plot} 2> {log}"
