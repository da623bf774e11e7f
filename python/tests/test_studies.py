"""The studies from Python: thin wrappers over the ones `fchps` runs."""

import json
import math

import pytest

import fchps


def test_a_grid_sweep_plans_runs_restarts_and_merges(tmp_path):
    manifest = str(tmp_path / "grid.json")
    plan = fchps.sweep_plan("grid", manifest, scenario="rc", set={"run.t_end_s": 1.0}, vary={"r.R_Ohm": [1000, 2000]})
    assert plan["study"] == "grid" and len(plan["items"]) == 2
    first = fchps.sweep_run(manifest, quiet=True)
    assert first == {"ran": 2, "skipped": 0, "failed": 0}
    again = fchps.sweep_run(manifest, quiet=True)  # finished rows are read back, not run again
    assert again == {"ran": 0, "skipped": 2, "failed": 0}
    merged = fchps.sweep_merge(manifest, quiet=True)
    assert merged["status"] == 0 and merged["missing"] == 0 and merged["failed"] == 0
    rows = merged["rows"]
    assert [row["status"] for row in rows] == ["ok", "ok"]
    assert [float(row["sets"]["r.R_Ohm"]) for row in rows] == [1000.0, 2000.0]
    # A row is the run: the same solver statistics as a direct run with those settings.
    direct = fchps.run("rc", set={"run.t_end_s": 1.0, "r.R_Ohm": 2000})
    for key in ("steps", "residual_evals", "jacobian_evals"):
        assert rows[1]["stats"][key] == direct.stats[key], key
    assert rows[1]["stats"]["steps"] != rows[0]["stats"]["steps"]  # another R, another run
    assert rows[1]["version"] == fchps.code_version()


def test_a_bad_key_in_a_plan_is_refused_before_anything_runs(tmp_path):
    manifest = tmp_path / "bad.json"
    with pytest.raises(fchps.UsageError, match="r.R_Ohmm"):
        fchps.sweep_plan("grid", str(manifest), scenario="rc", vary={"r.R_Ohmm": [1, 2]})
    assert not manifest.exists()


def test_tune_evaluates_the_papers_weights_by_the_scenarios_own_cost(tmp_path):
    out = tmp_path / "tune"
    r = fchps.tune(generations=1, population=2, seed=3, out=str(out), plot=False, quiet=True)
    # The paper's Q = diag(10, 0.143), R = 1e6 are step-30-35's own weights: the same cost as a plain run.
    plain = fchps.run("step-30-35")
    assert r["paper_cost"] == pytest.approx(plain.figures["lambda_cost"], rel=1e-12)
    costs = [g["best"]["cost"] for g in r["history"]]
    assert r["best"]["cost"] == min(costs) and math.isfinite(r["best"]["cost"])
    best = json.loads((out / "best.json").read_text())
    assert best["best"]["cost"] == r["best"]["cost"] and best["paper"]["cost"] == r["paper_cost"]
    assert best["best"]["log10_q_soc"] == r["best"]["log10_q_soc"]


def test_robustness_runs_table_2(tmp_path):
    r = fchps.robustness(set={"run.t_end_s": 20.0}, out=str(tmp_path / "rob"), quiet=True)
    assert r["status"] == 0
    table = r["table"]
    assert len(table) == 26 and all(row["status"] == "ok" for row in table)
    nominal = next(row for row in table if row["parameter"] == "nominal")
    assert nominal["e_pct2"] == 0.0  # the nominal filter against itself
    assert all(row["e_pct2"] > 0 for row in table if row["parameter"] != "nominal")
    assert len(r["combinations"]) == 4
