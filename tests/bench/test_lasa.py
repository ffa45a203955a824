"""`attractor bench lasa` on one shape, one seed: the real fit, JSON per shape and total."""

import json

from cli.main import main


def test_bench_lasa_runs_one_shape_end_to_end(tmp_path):
    out = tmp_path / "lasa"
    code = main(
        ["bench", "lasa", "--shapes", "line", "--repetitions", "1", "--no-figure",
         "--out-dir", str(out), "--json", str(tmp_path / "r.json")]
    )  # fmt: skip
    assert code == 0
    result = json.loads((tmp_path / "r.json").read_text())
    assert json.loads((out / "Line.json").read_text())["shape"] == "Line"
    ours = result["aggregate"]["ours, single"]["test"]
    assert ours["n"] == 3 and 0 <= ours["converged"] <= 3
    assert ours["rmse"] > 0 and ours["dtwd"] > 0
    assert result["aggregate"]["plain GMR, single"]["test"]["n"] == 3
    # Plain GMR at our K: scikit-learn at the K our fit of the same seed chose.
    assert result["aggregate"]["plain GMR at our K, single"]["test"]["n"] == 3
    runs = result["shapes"][0]["runs"]
    assert [r["k"] for r in runs["sklearn"]] == [r["k"] for r in runs["ours"]]


def test_a_bad_k_max_stops_before_any_fit(capsys):
    assert main(["bench", "lasa", "--shapes", "line", "--k-max", "1", "--no-figure"]) == 2
    assert capsys.readouterr().err.startswith("error: --k-max: k_max")


def test_a_bad_fit_option_stops_before_any_fit(capsys):
    args = ["bench", "lasa", "--shapes", "line", "--fit-option", "k_selection=halves"]
    assert main([*args, "--no-figure"]) == 2
    assert capsys.readouterr().err.startswith("error: --fit-option: k_selection")
