"""Snakemake adapter: results/methods/<method>.json, what a method's meshes depend on (provenance.method_code)."""
import json
from pathlib import Path

Path(snakemake.output[0]).write_text(json.dumps(snakemake.params.code, indent=1, sort_keys=True) + "\n")
Path(snakemake.log[0]).parent.mkdir(parents=True, exist_ok=True)
Path(snakemake.log[0]).write_text(f"wrote {snakemake.output[0]}\n")
