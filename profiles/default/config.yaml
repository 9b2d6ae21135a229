# Snakemake reads this workflow profile by default (profiles/default beside the Snakefile). After an interruption (Ctrl-C, a killed job,
# a power cut) the next run reruns the jobs whose outputs are incomplete instead of stopping;
# training resumes from results/igr/checkpoint.pt, and finished jobs are not redone.
rerun-incomplete: true
# A job that fails (an episode, a grasp) does not stop the others of a multi-hour run: every
# independent job still runs, and the run ends with an error that lists the failed ones.
keep-going: true
# Job selection by the greedy scheduler, not the ILP: with hundreds of ready jobs the ILP (and its
# input-size checks) kept Snakemake's own process at 15-20 % of one of the two cores.
scheduler: greedy
# Each job selection first reads the size of every input of every ready job, before it looks at
# free cores, and it runs again whenever a job ends: in the default study's evaluation phase (about
# 140 ready evaluation jobs of ~24 inputs each) that kept Snakemake's own process at 60 % of one of
# the two cores (36 CPU-s a minute, 2026-12-20). With 8 ready jobs considered per selection, drawn at
# random, 7 % (8 CPU-s in 2 minutes). The draw ignores rule priorities (the long explorations, priority
# 10, may start later than the first free core). On a machine with many more cores, raise it on the command line
# (e.g. --scheduler-subsample 64) so that each selection can fill them.
scheduler-subsample: 8
# Snakemake's job-rate limiter (default 100 jobs a second) re-runs the scheduling loop after each timespan, and every
# pass schedules the next: each finished job (its own pass) starts one more such chain (snakemake PR #3744). With
# 1-second chains, Snakemake's own process grew to 53 % of one of the two cores after 365 jobs of the default study,
# 2,980 CPU-s over the 693 jobs (2026-12-25, 9.27.1). 5-second chains run a fifth as many passes, at the same
# average limit; the price: a run ends up to 5 s after its last job (the pending timers are waited for).
max-jobs-per-timespan: "500/5s"
# A failed job's log is printed on the console (besides the one-line reason its script prints),
# so the error is seen where the run is watched, not only in results/logs/.
show-failed-logs: true
