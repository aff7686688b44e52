# Local runs: two cores, one solver run per core.
cores: 2
printshellcmds: true
rerun-incomplete: true
keep-going: false
