"""A short run of `attractor bench systems`: one system, few test trajectories."""

import json

from shared.cli.main import main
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
    assert result["code_version"]["commit"] and result["fit_options"]["k_max"] == 3


def test_a_bad_fit_option_stops_the_bench_before_any_fit(capsys):
    code = main(["bench", "systems", "--fit-option", "k_selection=segment", "--no-figures"])
    assert code == 2
    err = capsys.readouterr().err
    assert err.startswith("error: k_selection") and "Traceback" not in err


def test_the_two_attractor_fit_is_a_result_not_a_figure():
    """Fig. 15's model comes from bench/systems (its summary lands in the JSON with or
    without figures); the figure module only draws."""
    import argparse
    import subprocess
    import sys

    from shared.bench.systems.main import FIG15_TESTS, two_attractors
    from shared.ds import FitOptions

    options = FitOptions(k_max=3, select_k=False)
    result = two_attractors(options, argparse.Namespace(seed=0, subsample=5))
    assert result.model is not None and len(result.demos) == 20
    assert result.summary["options"] == {"restarts": 1, "k_max": 3}
    assert result.summary["K"] == result.model.n_components <= 3
    for (learned, true), system in zip(result.tests, result.systems, strict=True):
        assert learned.shape[1] == true.shape[0] == FIG15_TESTS
        assert 0.0 <= result.summary[f"tests_reaching_own_attractor_{system.name}"] <= 1.0
    imported = subprocess.run(
        [
            sys.executable,
            "-c",
            "import sys, shared.bench.systems.figures; print(sorted(sys.modules))",
        ],
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    assert (
        "'shared.bench.systems.main'" not in imported
        and "'shared.bench.systems.results'" in imported
    )
