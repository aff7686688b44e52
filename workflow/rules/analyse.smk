rule front:
    conda:
        "../envs/mfisph.yaml"
    input:
        lambda w: traj(w.run),
    output:
        f"{RES}/front/{{run}}.nc",
    log:
        f"{RES}/logs/front/{{run}}.log",
    shell:
        "mfisph analyse front {input} --out {output} 2> {log}"


rule profiles:
    conda:
        "../envs/mfisph.yaml"
    input:
        lambda w: traj(w.run),
    output:
        f"{RES}/profiles/{{run}}.nc",
    log:
        f"{RES}/logs/profiles/{{run}}.log",
    params:
        times=lambda w: " ".join(map(str, times_of(w.run))),
    shell:
        "mfisph analyse profiles {input} --times {params.times} --out {output} 2> {log}"


rule fields:
    conda:
        "../envs/mfisph.yaml"
    input:
        lambda w: traj(w.run),
    output:
        f"{RES}/fields/{{run}}.nc",
    log:
        f"{RES}/logs/fields/{{run}}.log",
    params:
        times=lambda w: " ".join(map(str, times_of(w.run))),
    shell:
        "mfisph analyse fields {input} --times {params.times} --out {output} 2> {log}"


rule energy:
    conda:
        "../envs/mfisph.yaml"
    input:
        lambda w: traj(w.run),
    output:
        f"{RES}/energy/{{run}}.nc",
    log:
        f"{RES}/logs/energy/{{run}}.log",
    shell:
        "mfisph analyse energy {input} --out {output} 2> {log}"
