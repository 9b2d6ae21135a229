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
# A failed job's log is printed on the console (besides the one-line reason its script prints),
# so the error is seen where the run is watched, not only in results/logs/.
show-failed-logs: true
