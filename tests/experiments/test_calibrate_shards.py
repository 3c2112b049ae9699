"""experiments.calibrate in shards: the merge of the shards' records gives the unsharded
run's files byte for byte, in any shard order; a missing shard is named."""

import json
from pathlib import Path

import numpy as np
import pytest
from hydra import compose, initialize_config_dir

from experiments import calibrate

CONF = str(Path(__file__).resolve().parents[2] / "conf")
# one fast method with its repeat calibration, few cases per shape
SMALL = ["only=[procrustes_replay]", "+methods.procrustes_replay.repeat=true",
         "calibrate.fractions=[0.3]", "calibrate.jitter=[0.0005]", "evaluate.fractions=[0.5]",
         "repeats.fractions=[0.3]", "repeats.jitter_steps=[0.1]", "repeats.warps=[0.01]"]
FILES = ("procrustes_replay.json", "procrustes_replay_repeat.json", "tube.json")


def _cfg(*overrides):
    with initialize_config_dir(config_dir=CONF, version_base=None):
        return compose("calibrate", overrides=[*SMALL, *overrides])


def test_merged_shards_equal_the_unsharded_run_bit_for_bit(tmp_path):
    calibrate.run(_cfg(), tmp_path / "full")
    for i in (2, 0, 1):   # any order
        meta = calibrate.run(_cfg("shard.count=3", f"shard.index={i}"), tmp_path / f"s{i}")
        assert meta["index"] == i
        assert not (tmp_path / f"s{i}" / "tube.json").exists()   # a shard fits nothing
    calibrate.run(_cfg(f"merge=[{tmp_path / 's1'},{tmp_path / 's0'},{tmp_path / 's2'}]"),
                  tmp_path / "merged")
    for name in FILES:
        full = (tmp_path / "full" / name).read_bytes()
        assert (tmp_path / "merged" / name).read_bytes() == full, name
    # each shard completed only its own shapes' cases
    kept = [len(np.load(tmp_path / f"s{i}" / "records.npz")["procrustes_replay:fit:idx"])
            for i in range(3)]
    total = json.loads((tmp_path / "s0" / "shard.json").read_text())["jobs"][0]["fit"]
    assert sum(kept) == total and 0 < max(kept) < total


def test_merge_names_the_missing_shard_and_a_config_mismatch(tmp_path):
    for i in (0, 2):
        calibrate.run(_cfg("shard.count=3", f"shard.index={i}", "evaluate.fractions=[0.3]"),
                      tmp_path / f"s{i}")
    with pytest.raises(ValueError, match=r"shards \[1\] of 3 are missing.*shard.index=1"):
        calibrate.run(_cfg(f"merge=[{tmp_path}]"), tmp_path / "merged")
    calibrate.run(_cfg("shard.count=3", "shard.index=1"), tmp_path / "s1")  # another config
    with pytest.raises(ValueError, match="shards disagree"):
        calibrate.run(_cfg(f"merge=[{tmp_path}]"), tmp_path / "merged")
    assert not (tmp_path / "merged" / "tube.json").exists()
