"""Our own objects outside YCB (data/own_objects/) and the overlays that split them: config/validation.yaml
(validation runs) and config/unseen.yaml (kept for the final study)."""

import copy
import importlib.util

import numpy as np
import pytest
import trimesh
import yaml

from actvh.data import dataset as ds
from actvh.pipeline.config_check import check_config, check_lists

from conftest import REPO

OWN = REPO / "data" / "own_objects"
MAX_FILE_BYTES = 300 * 1024


def _generator():
    spec = importlib.util.spec_from_file_location("make_own_objects", OWN / "make_own_objects.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


GEN = _generator()
SHIPPED = sorted(OWN.glob("*.ply"))


def _merged(name: str) -> dict:
    """config/config.yaml with config/<name> on top, as snakemake --configfile merges them."""
    from snakemake.utils import update_config, validate

    cfg = yaml.safe_load((REPO / "config" / "config.yaml").read_text())
    update_config(cfg, yaml.safe_load((REPO / "config" / name).read_text()))
    validate(cfg, str(REPO / "workflow" / "schemas" / "config.schema.yaml"), set_default=True)
    return cfg


def test_the_shipped_meshes_are_the_generators():
    assert len(SHIPPED) >= 12
    assert {p.stem for p in SHIPPED} == set(GEN.BUILDERS)
    assert set(GEN.VALIDATION) | set(GEN.UNSEEN) == set(GEN.BUILDERS)
    assert not set(GEN.VALIDATION) & set(GEN.UNSEEN)
    assert len(GEN.UNSEEN) < len(GEN.VALIDATION)
    for path in SHIPPED:
        built = GEN.build(path.stem)
        shipped = trimesh.load(path, force="mesh", process=False)
        assert len(shipped.faces) == len(built.faces), path.name
        assert np.allclose(shipped.bounds, built.bounds, atol=1e-6), path.name


@pytest.mark.parametrize("path", SHIPPED, ids=[p.stem for p in SHIPPED])
def test_each_own_mesh_passes_the_dataset_stage(path, tmp_path):
    """Prepared as the workflow's prepare_object job prepares it (read, cleaned, checked): one watertight
    body of positive volume, a real size in metres (ds.size_problem's limits), household sized
    (3-30 cm), resting on z = 0, a small file; usable as a test object."""
    assert path.stat().st_size < MAX_FILE_BYTES
    rep = ds.prepare_object(path.stem, tmp_path, {path.stem: str(path)})
    assert rep.status == "ok", rep.reason
    assert rep.watertight and rep.bodies == 1 and rep.volume_m3 > 0 and rep.dropped_faces == 0
    extents = np.array([rep.extent_x_m, rep.extent_y_m, rep.extent_z_m])
    assert ds.size_problem(extents) is None
    assert 0.03 - 1e-6 <= extents.max() <= 0.30 + 1e-6
    assert ds.require_usable(tmp_path, use="test_objects")["family"] == path.stem
    assert abs(ds.load_clean_mesh(tmp_path).bounds[0][2]) < 1e-6


def test_the_overlays_split_the_own_objects(repo, monkeypatch):
    monkeypatch.chdir(repo)  # custom mesh paths are relative to the working directory
    default = yaml.safe_load((repo / "config" / "config.yaml").read_text())
    val, unseen = _merged("validation.yaml"), _merged("unseen.yaml")
    assert set(val["custom_objects"]) == set(GEN.VALIDATION)
    assert set(unseen["custom_objects"]) == set(GEN.UNSEEN)
    for cfg in (val, unseen):
        assert all((repo / p).is_file() for p in cfg["custom_objects"].values())
        check_config(cfg)
        assert check_lists(cfg) == []
        assert cfg["train_objects"] == default["train_objects"]  # the same model as the final study's
        assert not set(cfg["custom_objects"]) & set(cfg["train_objects"])
    # the validation study tests the validation runs and the own validation objects, nothing else
    assert val["test_objects"] == default["validation_objects"] + list(GEN.VALIDATION)
    assert val["validation_objects"] == []
    assert all(r in val["test_objects"] for r in val["grasping"]["objects"] + val["long_exploration"]["runs"])
    # the final study: the default test runs and the unseen own objects
    assert unseen["test_objects"] == default["test_objects"] + list(GEN.UNSEEN)
    # no unseen object appears where settings are chosen
    for name in ("config.yaml", "validation.yaml"):
        text = (repo / "config" / name).read_text()
        assert not [o for o in GEN.UNSEEN if o in text], name


def test_a_validation_study_may_not_test_the_test_objects(repo, monkeypatch):
    monkeypatch.chdir(repo)
    cfg = copy.deepcopy(_merged("validation.yaml"))
    cfg["validation_objects"] = ["050_medium_clamp"]
    cfg["test_objects"] = cfg["test_objects"] + ["051_large_clamp"]
    with pytest.raises(ValueError, match="validation_objects: '050_medium_clamp' is of the family '050-052_clamp'"):
        check_config(cfg)
