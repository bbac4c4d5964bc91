"""lauv_recorder parameters: declared = `lauv config dump lauv_recorder`, read-only at runtime,
metadata records from metadata_file / metadata_json, bad values rejected by name."""
from __future__ import annotations

import json

import pytest

from lauv_bringup import recorder as RC
from lauv_msgs_py.core.errors import ParameterError

pytestmark = pytest.mark.ros



def test_declared_parameters_equal_config_dump(rclpy_context, tmp_path, monkeypatch):
    from rclpy.parameter import Parameter

    from conftest import assert_declared_equal_dump
    from lauv_msgs_py.bag import BagReader

    monkeypatch.chdir(tmp_path)   # the default output is ./run.mcap
    node = RC.RecorderNode(context=rclpy_context)
    try:
        assert_declared_equal_dump(node, "lauv_recorder")
        assert not node.set_parameters([Parameter("output", value="other.mcap")])[0].successful
    finally:
        stats = node.close()
        node.destroy_node()
    assert stats["messages_written"] == 0
    r = BagReader(tmp_path / "run.mcap")
    assert r.complete and "lauv_recorder" in r.metadata


def test_metadata_sources(tmp_path):
    f = tmp_path / "info.yaml"
    f.write_text("lauv_run:\n  scenario: s1\n  seed: 3\nlauv_parameters:\n  lauv_simulator: 'a: 1'\n")
    meta = RC.load_metadata(str(f), json.dumps({"lauv_run": {"law": "dsc"}}))
    assert meta == {"lauv_run": {"scenario": "s1", "seed": 3, "law": "dsc"},
                    "lauv_parameters": {"lauv_simulator": "a: 1"}}
    with pytest.raises(ParameterError, match="metadata_json"):
        RC.load_metadata("", "{not json")
    with pytest.raises(ParameterError, match="metadata_file"):
        RC.load_metadata(str(tmp_path / "missing.json"), "")
    with pytest.raises(ParameterError, match="compression"):
        RC.RecorderConfig(compression="gzip")
    with pytest.raises(ParameterError, match="max_chunk_age_s"):
        RC.RecorderConfig(max_chunk_age_s=0.0)
