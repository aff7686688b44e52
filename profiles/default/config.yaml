# Local runs: the core count comes from the command line (`snakemake -j2`: two cores, one
# solver run per core). No `cores:` here: with it, Snakemake 9 lets -j2 start two 2-thread jobs
# at once on 2 cores, and the timing targets (scaling, skip benchmark) then time each other.
printshellcmds: true
rerun-incomplete: true
keep-going: false
