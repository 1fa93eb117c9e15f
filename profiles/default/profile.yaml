# Used automatically by a bare `snakemake` in this folder (the workflow profile).
cores: all                # every core of this machine (the figures are drawn in parallel)
force-use-threads: true  # run: jobs (the steps, workflow/rules/products.smk) in threads of this
                         # process, not each in a new Snakemake process
rerun-incomplete: true   # a job a kill interrupted is simply run again
nolock: true             # no lock left behind by a kill (publish takes its own, see README)
printshellcmds: false
