# The gallery (`snakemake -j2 gallery`): standard scenes against published data or analytic
# answers (mfisph/studies/gallery.py), at the resolutions of config `gallery:`. A run that diverges
# is a result here: `mfisph run --allow-divergence` records it, and the table and the
# case's figure say where it stopped.
import os


rule gallery_run:
    conda:
        "../envs/mfisph.yaml"
    input:
        scene=lambda w: f"config/scenes/{GAL_CASES[w.case][0]}.yaml",
    output:
        f"{RES}/gallery/{{case}}.status.json",
    log:
        f"{RES}/logs/gallery/{{case}}.log",
    params:
        dx=lambda w: GAL_CASES[w.case][1],
        out=lambda w: f"{RES}/gallery/{w.case}.nc",
    threads: 1
    shell:
        "NUMBA_NUM_THREADS={threads} mfisph run {input.scene} --dx {params.dx} "
        "--out {params.out} --overwrite --no-resume --progress on "
        "--allow-divergence {output} 2> {log}"


rule gallery:
    conda:
        "../envs/mfisph.yaml"
    input:
        expand(f"{RES}/gallery/{{case}}.status.json", case=GAL_CASES),
    output:
        table=f"{RES}/gallery/gallery.csv",
        plots=[report(f"{RES}/gallery/{scene}.png", caption="../report/gallery.rst",
                      category="Gallery") for scene in GAL],
    log:
        f"{RES}/logs/gallery.log",
    params:
        runs=" ".join(f"{RES}/gallery/{c}.nc" for c in GAL_CASES),
        plots=lambda w, output: os.path.dirname(output.table),
    shell:
        "mfisph gallery {params.runs} --table {output.table} --plots {params.plots} "
        "> {log} 2>&1"
