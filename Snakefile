# mfisph pipeline: every figure of Pu et al. (2016) from one `snakemake -j2`.
# Thin by design: rules call the `mfisph` CLI; the library never imports Snakemake.
from snakemake.utils import validate


configfile: "config/config.yaml"


validate(config, "workflow/schemas/config.schema.yaml")

RES = config["results"]
RUNS = {r["name"]: r for r in config["runs"]}
FIG = config["figures"]
for key in ("reference", "no_turbulence", "ramp"):
    if FIG[key] not in RUNS:
        raise ValueError(f"config figures.{key}: {FIG[key]!r} is not a run name")
for name in FIG["resolutions"]:
    if name not in RUNS:
        raise ValueError(f"config figures.resolutions: {name!r} is not a run name")


include: "workflow/rules/common.smk"
include: "workflow/rules/simulate.smk"
include: "workflow/rules/analyse.smk"
include: "workflow/rules/figures.smk"
include: "workflow/rules/benchmark.smk"
include: "workflow/rules/stress.smk"
include: "workflow/rules/validate.smk"
include: "workflow/rules/gallery.smk"
include: "workflow/rules/projection.smk"
include: "workflow/rules/budget.smk"


rule all:
    input:
        WARM_UP,
        figures_all(),
        expand(f"{RES}/front/{{run}}.nc", run=RUNS),
        expand(f"{RES}/energy/{{run}}.nc", run=RUNS),
