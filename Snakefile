# Act-VH: active visuo-haptic object shape completion, reproduced in simulation.
# The logic lives in the actvh package; the rules are in workflow/rules/.
from snakemake.utils import min_version

min_version("9.0")


configfile: "config/config.yaml"


report: "workflow/report/workflow.rst"


include: "workflow/rules/common.smk"


wildcard_constraints:
    object="[A-Za-z0-9_.-]+",
    run="[A-Za-z0-9_.-]+(@[a-z0-9]+)?",
    rep="[0-9]+",


include: "workflow/rules/dataset.smk"
include: "workflow/rules/train.smk"
include: "workflow/rules/sim.smk"
include: "workflow/rules/episodes.smk"
include: "workflow/rules/evaluate.smk"
include: "workflow/rules/figures.smk"
include: "workflow/rules/grasping.smk"


rule all:
    default_target: True
    input:
        all_targets(),
