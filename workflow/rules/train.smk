# IGR stage: train the multi-shape IGR auto-decoder on the samples of every training object.


# The IGR checkpoint the episodes use: igr.pretrained when set (a shipped model, checked and
# located in common.smk), else the trained one.
IGR_MODEL = str(IGR_PRETRAINED) if IGR_PRETRAINED is not None else "results/igr/model.pt"
# Resources of the training job; a GPU only when igr.device is cuda.
IGR_RESOURCES = {
    "mem_mb": RES["train_igr"]["mem_mb"],
    "runtime": RES["train_igr"]["runtime_min"],
}
if str(config["igr"]["device"]).startswith("cuda"):
    IGR_RESOURCES["gpu"] = 1


rule train_igr:
    """Train the IGR shape prior (resumes from results/igr/checkpoint.pt after an interruption)."""
    input:
        samples=train_samples,
    output:
        model="results/igr/model.pt",
        info="results/igr/model.json",
        loss_csv="results/igr/loss.csv",
        loss_png=report(
            "results/igr/loss.png",
            caption="../report/loss.rst",
            category="IGR training",
        ),
    log:
        "results/logs/train_igr.log",
    benchmark:
        "results/benchmarks/train_igr.tsv"
    threads: RES["train_igr"]["threads"]
    conda:
        CONDA_ENV
    resources:
        **IGR_RESOURCES,
    params:
        # the network and training settings only (actvh.pipeline.provenance): resources, checkpoint_every and
        # the completion block rerun no training; the script reads checkpoint_every from the config
        igr=igr_training_params(config["igr"]),
    script:
        "../scripts/train_igr.py"
