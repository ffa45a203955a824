"""A short run of `attractor bench systems`: one system, few test trajectories."""

import json

from cli.main import main
from shared.eval.table_iv import METRIC_NAMES


def test_bench_systems_smoke(tmp_path, capsys):
    out = tmp_path / "out.json"
    code = main(
        ["bench", "systems", "--quick", "--systems", "system2", "--noise", "--k-max", "3"]
        + ["--json", str(out), "--out-dir", str(tmp_path / "fig")]
    )
    result = json.loads(out.read_text())
    (entry,) = result["systems"]
    assert entry["name"] == "system2" and entry["dim"] == 2 and entry["n_demos"] == 6
    for key in ("K", "locally_stable", "converged_fraction", "region_volume_ratio"):
        assert key in entry
    assert entry["locally_stable"] is True and entry["converged_fraction"] == 1.0
    assert code == 0
    assert set(entry["metrics"]) == set(METRIC_NAMES)
    assert set(entry["noisy"]["metrics"]) == set(METRIC_NAMES)
    assert entry["paper"]["K"] == 2 and entry["paper"]["MPP"] == 0.01
    assert entry["fit_seconds"] > 0 and entry["spurious_attractors"] == []
    assert all(m >= 0 for m in entry["metrics"].values())
    assert (tmp_path / "fig" / "system2.png").stat().st_size > 10_000
    assert "system2" in capsys.readouterr().out


def test_a_bad_fit_option_stops_the_bench_before_any_fit(capsys):
    code = main(["bench", "systems", "--fit-option", "k_selection=segment", "--no-figures"])
    assert code == 2
    err = capsys.readouterr().err
    assert err.startswith("error: k_selection") and "Traceback" not in err
