# Example profile for a SLURM cluster: `snakemake --profile profiles/slurm`.
# Needs the executor plugin: pip install -e '.[slurm]'. Copy this file to your site's global
# profile (~/.config/snakemake/<site>/profile.yaml) and set the account and partition there;
# the workflow profile profiles/default/ still applies its settings on top.
executor: slurm             # submit every job with sbatch (snakemake-executor-plugin-slurm)
jobs: 20                    # at most this many jobs queued or running at once
latency-wait: 30            # seconds to wait for outputs to appear on a shared file system
retries: 1                  # resubmit a job once if the node fails
default-resources:          # site settings; per-rule mem_mb and runtime are set in the rules
  slurm_account: "your-account"
  slurm_partition: "your-partition"
