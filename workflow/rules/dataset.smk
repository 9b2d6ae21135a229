# Dataset stage: clean every object of the catalogue, sample the ones in the split, write the manifest.


rule prepare_object:
    """Clean one object's mesh; write the metre and normalised meshes and the transform."""
    input:
        mesh=object_source,
    output:
        info="results/dataset/{object}/info.json",
        mesh="results/dataset/{object}/mesh.ply",
        normalised="results/dataset/{object}/mesh_normalised.ply",
        transform="results/dataset/{object}/transform.json",
    params:
        custom_objects=object_custom_entry,
        min_component_faces=config["dataset"]["min_component_faces"],
    log:
        "results/logs/dataset/{object}.prepare.log",
    benchmark:
        "results/benchmarks/dataset/{object}.prepare.tsv"
    threads: RES["prepare_object"]["threads"]
    conda:
        CONDA_ENV
    resources:
        mem_mb=RES["prepare_object"]["mem_mb"],
        runtime=RES["prepare_object"]["runtime_min"],
    script:
        "../scripts/prepare_object.py"


rule sample_object:
    """Surface samples with normals of one object in every training rotation."""
    input:
        info="results/dataset/{object}/info.json",
        normalised="results/dataset/{object}/mesh_normalised.ply",
    output:
        samples="results/dataset/{object}/samples.npz",
    params:
        rotations=config["dataset"]["rotations"],
        samples_per_mesh=config["dataset"]["samples_per_mesh"],
        seed=config["dataset"]["seed"],
    log:
        "results/logs/dataset/{object}.sample.log",
    benchmark:
        "results/benchmarks/dataset/{object}.sample.tsv"
    threads: RES["sample_object"]["threads"]
    conda:
        CONDA_ENV
    resources:
        mem_mb=RES["sample_object"]["mem_mb"],
        runtime=RES["sample_object"]["runtime_min"],
    script:
        "../scripts/sample_object.py"


rule dataset_manifest:
    """One CSV row per object of the catalogue: source, split, watertight, extents, faces, status."""
    input:
        expand("results/dataset/{object}/info.json", object=MANIFEST_OBJECTS),
    output:
        "results/dataset/manifest.csv",
    params:
        train=TRAIN_OBJECTS,
        test=TEST_RUNS,
        validation=VALIDATION_RUNS,
    log:
        "results/logs/dataset/manifest.log",
    benchmark:
        "results/benchmarks/dataset/manifest.tsv"
    threads: RES["dataset_manifest"]["threads"]
    conda:
        CONDA_ENV
    resources:
        mem_mb=RES["dataset_manifest"]["mem_mb"],
        runtime=RES["dataset_manifest"]["runtime_min"],
    script:
        "../scripts/dataset_manifest.py"
