"""`attractor bench dmp --quick`: both data sets, every method on every scenario."""

import json
import math

from shared.cli.main import main

SCENARIOS = {"reproduce", "generalise_middle", "spatial_left", "spatial_right"}
SCENARIOS |= {"temporal_farther", "temporal_closer"}


def test_bench_dmp_quick(tmp_path, capsys):
    out = tmp_path / "dmp.json"
    code = main(["bench", "dmp", "--quick", "--json", str(out), "--out-dir", str(tmp_path)])
    assert code == 0
    result = json.loads(out.read_text())
    assert result["code_version"]["commit"]
    assert [d["dataset"] for d in result["datasets"]] == ["curved_2d", "pingpong_3d"]
    for data in result["datasets"]:
        assert data["fit"]["ours"]["passed"] and data["fit"]["ours"]["k"] >= 2
        assert set(data["scenarios"]) >= SCENARIOS
        for per_method in data["scenarios"].values():
            assert {"ours", "dmp", "dmp pooled"} <= set(per_method)
            values = [v for m in per_method.values() for v in m.values()]
            assert all(math.isfinite(v) for v in values if isinstance(v, float))
        reproduce = data["scenarios"]["reproduce"]["ours"]
        assert reproduce["hausdorff"] < 0.25 * data["extent"]
    assert (tmp_path / "dmp_overlays.png").stat().st_size > 10_000
    assert "ours K=" in capsys.readouterr().out
