"""actvh.pipeline.memo: digests, the content-addressed store's round trip, misses and damaged entries."""

import logging

import numpy as np
import pytest

from actvh.pipeline import memo as M


def test_a_digest_changes_with_any_part_and_not_with_the_order_of_keys():
    a = np.arange(6, dtype=np.float32).reshape(2, 3)
    base = M.digest(points=a, seed=3, settings={"steps": 300, "chains": 1})
    assert base == M.digest(settings={"chains": 1, "steps": 300}, seed=3, points=a.copy())
    assert base != M.digest(points=a, seed=4, settings={"steps": 300, "chains": 1})
    assert base != M.digest(points=a.astype(np.float64), seed=3, settings={"steps": 300, "chains": 1})  # dtype
    assert base != M.digest(points=a.reshape(3, 2), seed=3, settings={"steps": 300, "chains": 1})  # shape
    b = a.copy()
    b[1, 2] = np.nextafter(b[1, 2], 10, dtype=np.float32)  # one bit
    assert base != M.digest(points=b, seed=3, settings={"steps": 300, "chains": 1})
    with pytest.raises(TypeError, match="cannot hash a object"):
        M.digest(x=object())


def test_the_machine_names_the_cpu_flags_and_torchs_threads():
    import torch

    m = M.machine()
    assert set(m["flags"]) <= set(M.CPU_FLAGS)
    assert m["torch"]["threads"] == torch.get_num_threads() and m["torch"]["version"] == torch.__version__


def test_an_entry_round_trips_bit_for_bit_and_no_store_keeps_nothing(tmp_path):
    memo = M.Memo(tmp_path / "memo")
    arrays = {"latent": np.random.default_rng(0).normal(size=8).astype(np.float32), "scale": np.float64(1 / 3),
              "info": '{"chains": 1}'}
    key = M.digest(seed=1)
    assert memo.load("kind", key) is None and (memo.hits, memo.misses) == (0, 1)
    memo.save("kind", key, arrays)
    got = memo.load("kind", key)
    assert memo.hits == 1
    assert got["latent"].dtype == np.float32 and np.array_equal(got["latent"], arrays["latent"])
    assert float(got["scale"]) == 1 / 3 and str(got["info"]) == '{"chains": 1}'
    assert [p.name for p in (tmp_path / "memo").rglob("*") if p.is_file()] == [f"{key}.npz"]  # no temporary left
    off = M.Memo(None)
    assert not off and off.load("kind", key) is None
    off.save("kind", key, arrays)  # nothing happens


def test_a_damaged_or_foreign_entry_is_a_miss_that_is_written_anew(tmp_path, caplog):
    memo = M.Memo(tmp_path)
    key, other = M.digest(seed=1), M.digest(seed=2)
    memo.save("kind", key, {"x": np.ones(3)})
    path = memo.path("kind", key)
    path.write_bytes(path.read_bytes()[:40])  # cut short
    with caplog.at_level(logging.WARNING):
        assert memo.load("kind", key) is None
    assert "cannot be read" in caplog.text and str(path) in caplog.text
    memo.save("kind", key, {"x": np.ones(3)})
    assert np.array_equal(memo.load("kind", key)["x"], np.ones(3))
    memo.path("kind", other).parent.mkdir(parents=True, exist_ok=True)
    memo.path("kind", other).write_bytes(path.read_bytes())  # an entry filed under another key
    assert memo.load("kind", other) is None
