# Used automatically by a bare `snakemake` in this folder (the workflow profile).
cores: all                # every core of this machine (the products job draws its figures in parallel)
rerun-incomplete: true   # a job a kill interrupted is simply run again
nolock: true             # no lock left behind by a kill (publish takes its own, see README)
printshellcmds: false
