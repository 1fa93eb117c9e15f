# Used automatically by a bare `snakemake` in this folder (the workflow profile).
cores: all                # every core of this machine (the products job draws its figures in parallel)
show-failed-logs: true    # print a failed job's log, which holds the error message
printshellcmds: false
