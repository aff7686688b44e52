# SLURM cluster: each rule becomes a job; resources come from the rules (mem_mb, runtime).
# Use: snakemake --workflow-profile profiles/slurm
executor: slurm
jobs: 20
rerun-incomplete: true
latency-wait: 60
default-resources:
  slurm_partition: "compute"
  mem_mb: 2000
  runtime: 30
