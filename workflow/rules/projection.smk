# One numerics setting's values against each other (mfisph/studies/projection.py), each scene of
# the study's config block at each resolution once per value, everything else at the defaults:
# `snakemake -j2 projection` (the compact PPE against the exact projection, config
# `projection:`) and `snakemake -j2 surface` (P = 0 on the free surface against the extrapolated
# surface rows, config `surface:`); a block's `numerics:` applies to every run of its study. A
# run that diverges is a result: `--allow-divergence` records it and the table says where it
# stopped.


for _study, (_setting, _block, _cases) in COMPARISONS.items():

    rule:
        name:
            f"{_study}_run"
        conda:
            "../envs/mfisph.yaml"
        input:
            scene=lambda w, cases=_cases: f"config/scenes/{cases[w.case][0]}.yaml",
        output:
            f"{RES}/{_study}/{{case}}.status.json",
        log:
            f"{RES}/logs/{_study}/{{case}}.log",
        params:
            dx=lambda w, cases=_cases: cases[w.case][1],
            value=lambda w, cases=_cases: cases[w.case][2],
            setting=_setting,
            t_end=lambda w, cases=_cases, block=_block: (
                f"--t-end {block['t_end'][cases[w.case][0]]}"
                if cases[w.case][0] in block.get("t_end", {}) else ""),
            numerics=" ".join(f"--set {k}={str(v).lower() if isinstance(v, bool) else v}"
                              for k, v in _block.get("numerics", {}).items()),
            out=lambda w, study=_study: f"{RES}/{study}/{w.case}.nc",
        threads: 1
        shell:
            "NUMBA_NUM_THREADS={threads} mfisph run {input.scene} --dx {params.dx} "
            "{params.t_end} {params.numerics} --set {params.setting}={params.value} "
            "--out {params.out} "
            "--overwrite --no-resume --progress on --allow-divergence {output} 2> {log}"

    rule:
        name:
            _study
        conda:
            "../envs/mfisph.yaml"
        input:
            expand(f"{RES}/{_study}/{{case}}.status.json", case=_cases),
        output:
            table=f"{RES}/{_study}/{_study}.csv",
            plot=report(f"{RES}/{_study}/{_study}.png", caption=f"../report/{_study}.rst",
                        category="Fast and accurate"),
        log:
            f"{RES}/logs/{_study}.log",
        params:
            runs=" ".join(f"{RES}/{_study}/{c}.nc" for c in _cases),
            still=" ".join(_block.get("still", [])),
            setting=_setting,
        shell:
            "mfisph projection {params.runs} --still {params.still} --setting {params.setting} "
            "--table {output.table} --plot {output.plot} > {log} 2>&1"
