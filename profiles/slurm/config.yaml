# Snakemake profile for a SLURM cluster (snakemake-executor-plugin-slurm, pinned in environment.txt):
#   .venv/bin/snakemake --profile profiles/slurm
# Tried on a real single-node SLURM 22.05, with and without accounting (tests/test_slurm.py,
# pytest -m slurm; tests/slurm/local_cluster.sh starts such a cluster).
#
# Account and partition: none is set here, so every job goes to the cluster's default partition under
# your default account (on a cluster without accounting, none is needed). To choose them, add
#   --default-resources slurm_account=ACCOUNT slurm_partition=PARTITION
# (every rule declares its own threads, mem_mb and runtime, so nothing else is needed there); the
# executor checks the account with sacctmgr and stops before submitting when it does not exist.
# train_igr asks for a GPU (sbatch --gpus=1) when igr.device is cuda (config/paper.yaml); send it to a
# GPU partition with --set-resources train_igr:slurm_partition=gpu.
#
# The workflow profile (profiles/default) applies too and wins key by key: its scheduler-subsample: 8
# lets each job selection submit up to 8 jobs (more with every job that ends). To fill 200 slots at
# once, pass --scheduler-subsample 200 on the command line (Snakemake's own process then reads every
# ready job's input sizes at each selection: seconds per selection with a hundred ready jobs).
executor: slurm
jobs: 200
latency-wait: 60
retries: 1
rerun-incomplete: true
printshellcmds: true
show-failed-logs: true      # a failed job's log on the console
# Job states from squeue, which works with and without accounting. The executor's default, sacct, fails
# on a cluster without accounting, and Snakemake then waits forever for jobs that have finished.
# Where the cluster forgets finished jobs within 120 s (MinJobAge) and sacct exists, the executor
# falls back to sacct by itself.
slurm-status-command: squeue
# Keep the SLURM log of every job (.snakemake/slurm_logs/rule_<rule>/<wildcards>/<jobid>.log), not only of
# failed ones; the job's own log is under results/logs/ as in a local run.
slurm-keep-successful-logs: true
