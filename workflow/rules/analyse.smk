rule products:
    """The four per-run products of one trajectory, read once: dense-front position, interface
    and free-surface profiles, gridded fields and the energy budget (CF NetCDF each). Every run
    gets all four (a run whose fields no figure reads still has them, for the notebooks; the
    ramp's front is its first fluid's, the lock fluid's); one failing product fails the job
    and writes none of them."""
    conda:
        "../envs/mfisph.yaml"
    input:
        lambda w: traj(w.run),
    output:
        front=f"{RES}/front/{{run}}.nc",
        profiles=f"{RES}/profiles/{{run}}.nc",
        fields=f"{RES}/fields/{{run}}.nc",
        energy=f"{RES}/energy/{{run}}.nc",
    log:
        f"{RES}/logs/products/{{run}}.log",
    params:
        times=lambda w: " ".join(map(str, times_of(w.run))),
    shell:
        "mfisph analyse front profiles fields energy {input} --times {params.times} "
        "--out {output.front} {output.profiles} {output.fields} {output.energy} 2> {log}"
