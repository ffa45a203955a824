"""`attractor bench lasa` on one shape, one seed: the real fit, JSON per shape and total."""

import json

from shared.cli.main import main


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


def test_shapes_in_two_processes_give_the_results_of_one(tmp_path):
    def run(jobs: int) -> dict:
        path = tmp_path / f"r{jobs}.json"
        args = ["bench", "lasa", "--shapes", "line,sine", "--repetitions", "1", "--no-gmr"]
        assert main([*args, "--jobs", str(jobs), "--out-dir", str(tmp_path / f"o{jobs}"),
                     "--json", str(path)]) == 0  # fmt: skip
        return json.loads(path.read_text())

    one, two = run(1), run(2)
    assert [s["shape"] for s in two["shapes"]] == ["Line", "Sine"]
    assert (tmp_path / "o2" / "lasa_grid.png").stat().st_size > 0
    for a, b in zip(one["shapes"], two["shapes"], strict=True):
        ours_a, ours_b = a["runs"]["ours"][0], b["runs"]["ours"][0]
        assert ours_a["k"] == ours_b["k"]
        assert ours_a["test"]["rmse"] == ours_b["test"]["rmse"]
