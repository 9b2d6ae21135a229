"""Snakemake adapter: clean one object (actvh.data.dataset.prepare_object)."""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(snakemake.scriptdir).parents[1]))
from actvh.data.dataset import prepare_object  # noqa: E402
from actvh.pipeline.logs import setup_logging  # noqa: E402

log = setup_logging(snakemake.log[0])
rep = prepare_object(
    snakemake.wildcards.object,
    Path(snakemake.output.info).parent,
    custom_objects=snakemake.params.custom_objects,
    min_component_faces=snakemake.params.min_component_faces,
)
log.info("%s: %s %s, %d faces, %d bodies, dropped %d components (%d faces), extents %.3f x %.3f x %.3f m",
         rep.object, rep.status, rep.reason, rep.faces, rep.bodies, rep.dropped_components,
         rep.dropped_faces, rep.extent_x_m, rep.extent_y_m, rep.extent_z_m)
