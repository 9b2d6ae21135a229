# Snakemake profile for a SLURM cluster (snakemake-executor-plugin-slurm, pinned in environment.txt).
#   .venv/bin/snakemake --profile profiles/slurm
# Set your account and partition below (or with --default-resources on the command line).
# Every rule declares threads, mem_mb and runtime (minutes); train_igr asks for a GPU when
# igr.device is cuda (use config/paper.yaml there).
executor: slurm
jobs: 200
latency-wait: 60
retries: 1
rerun-incomplete: true
printshellcmds: true
show-failed-logs: true      # a failed job's log on the console
default-resources:
  slurm_account: "your_account"
  slurm_partition: "your_partition"
  mem_mb: 2000
  runtime: 30
