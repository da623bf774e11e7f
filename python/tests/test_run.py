"""Runs from Python: the same lookup, keys, units and results as `fchps run`."""

import os

import numpy as np
import pytest

import fchps
from conftest import read_summary, run_cli


@pytest.fixture(scope="module")
def sim1_cli(cli, tmp_path_factory):
    out = tmp_path_factory.mktemp("sim1-cli")
    status, _, err = run_cli(cli, "run", "sim1", "--set", "ekf.sample_time_s=0.5", "--out", str(out))
    assert status == 0, err
    return read_summary(out)


@pytest.fixture(scope="module")
def sim1():
    return fchps.run("sim1", set={"ekf.sample_time_s": 0.5})


def test_sim1_final_soc_equals_the_command_line(sim1, sim1_cli):
    assert sim1.ok
    assert sim1.summary["soc_final"] == pytest.approx(sim1_cli["soc_final"], abs=1e-12)
    assert sim1.figures["soc_final"] == pytest.approx(sim1_cli["soc_final"], abs=1e-12)
    # The column's last row is the figure, and every count the solver reports agrees.
    assert sim1["battery.soc"][-1] == pytest.approx(sim1_cli["soc_final"], abs=1e-12)
    for key in ("steps", "residual_evals", "jacobian_evals", "events", "unknowns"):
        assert sim1.summary[key] == sim1_cli[key], key


def test_results_are_arrays_with_units(sim1):
    t = sim1.time
    assert isinstance(t, np.ndarray) and t.dtype == np.float64
    assert t[0] == 0.0 and t[-1] == 500.0 and len(t) == len(sim1) == 1001  # every 0.5 s
    soc = sim1["battery.soc"]
    assert soc.shape == t.shape
    assert soc[0] == pytest.approx(0.5, abs=1e-15) and soc.min() > 0.5 - 1e-12 and soc.max() < 0.8  # 50 % towards 80 %
    assert sim1.unit("fc.lambda_O2") == "1"
    assert sim1.units["battery.v"] == "V" and sim1.unit("time") == "s"
    assert "fc.lambda_O2" in sim1 and "nope" not in sim1
    # The load follows the power request of the scenario file: 40 kW just before 250 s.
    p = sim1["load.P"]
    assert p[np.searchsorted(t, 249.0)] == pytest.approx(40e3, rel=1e-6)


def test_an_unrecorded_column_raises_key_error_with_close_names(sim1):
    with pytest.raises(KeyError, match="battery.soc"):
        sim1["battery.socc"]


def test_settings_by_key_change_the_run():
    r = fchps.run("rc", set={"r.R_Ohm": 2000, "run.t_end_s": 2.0})
    assert r.t_reached == 2.0 and r.time[-1] == 2.0
    tau = 2000 * 1e-3
    np.testing.assert_allclose(r["c.v"], 10 * (1 - np.exp(-r.time / tau)), rtol=1e-6, atol=1e-9)


def test_a_scenario_lists_and_checks_its_keys():
    s = fchps.Scenario("sim1")
    assert s.kind == "scenario" and s.system == "fchps"
    assert s.value("ekf.sample_time_s") == "1"
    s.set("ekf.sample_time_s", 0.5).set("battery.cell.soc0", 0.6)
    assert s.value("battery.cell.soc0") == "0.6"
    row = next(r for r in s.settings() if r["key"] == "battery.cell.soc0")
    assert row["origin"].startswith("--set") and row["unit"] == "1"
    # A refused key leaves the settings as they were.
    with pytest.raises(fchps.UsageError, match="ekf.sample_time"):
        s.set("ekf.sample_time", 2)
    assert s.value("ekf.sample_time_s") == "0.5"


def test_bad_keys_and_values_raise_usage_error_naming_the_key():
    with pytest.raises(fchps.UsageError, match=r"unknown key 'r\.R_Ohms'.*r\.R_Ohm"):
        fchps.run("rc", set={"r.R_Ohms": 1})
    with pytest.raises(fchps.UsageError, match=r"r\.R_kOhm.*is in Ohm: write r\.R_Ohm"):
        fchps.run("rc", set={"r.R_kOhm": 1})
    with pytest.raises(fchps.UsageError, match="r.R_Ohm"):
        fchps.run("rc", set={"r.R_Ohm": -5})
    with pytest.raises(fchps.UsageError, match="unknown scenario, model or system 'sim11'.*sim1"):
        fchps.run("sim11")
    with pytest.raises(ValueError):  # UsageError is a ValueError
        fchps.check("rc", set={"run.rtol": "abc"})
    with pytest.raises(fchps.ModelError, match="record: no variable or observable matches 'c.vv'; did you mean c.v"):
        fchps.run("rc", record=["c.vv"])


def test_a_failed_run_raises_run_error_with_the_partial_result():
    # The series R-L-C's 1 V step at 1 ms (circuits.cpp): 50 steps per output are too few after the step.
    with pytest.raises(fchps.RunError) as caught:
        fchps.run("rlc", set={"run.max_steps": 50})
    e = caught.value
    assert e.status == "failed" and "IDA_TOO_MUCH_WORK" in e.message and e.message in str(e)
    r = e.result
    assert isinstance(r, fchps.Result) and r.status == "failed" and not r.ok and r.message == e.message
    assert 2 < len(r) < 101 and 0 < r.t_reached < r.t_end  # the rows up to the failure are kept
    t = r.time
    assert t[-1] <= r.t_reached
    # ... and they are right: before the step nothing moves, the source follows the step signal.
    np.testing.assert_array_equal(r["c.v"][t < 1e-3], 0.0)
    np.testing.assert_array_equal(r["step.y"], np.where(t > 1e-3, 1.0, 0.0))  # outputs at events are left limits
    # check=False returns the same outcome instead.
    quiet = fchps.run("rlc", set={"run.max_steps": 50}, check=False)
    assert quiet.status == "failed" and len(quiet) == len(r)


def test_a_protective_stop_raises_run_error_with_the_reason():
    # An 80 kW load drains the pack to its cut-off (list values as in a scenario file).
    with pytest.raises(fchps.RunError) as caught:
        fchps.run("sim1", set={"load.time_s": [0, 20], "load.power_W": [20e3, 80e3], "run.t_end_s": 200})
    e = caught.value
    r = e.result
    assert e.status == "stopped" == r.status and r.stop_reason and r.stop_reason in e.message
    # The cut-off is the cell's voltage at the step (v = 2.8 V per cell), and the rows before it are kept.
    assert "cut-off v_min = 2.8 V at t = 20 s" in r.stop_reason and r.t_reached == 20.0
    assert len(r) == 41 and r.time[-1] == 20.0 and r["battery.v"].min() > 28 * 2.8


def test_out_writes_the_same_files_as_the_command_line(tmp_path):
    r = fchps.run("rc", set={"run.t_end_s": 1.0}, out=str(tmp_path))
    assert r.out == str(tmp_path)
    summary = read_summary(tmp_path)
    assert summary["status"] == "ok" and summary["recorded"] == len(r)
    header = (tmp_path / "results.csv").read_text().splitlines()[0]
    assert header == "time [s]," + ",".join(f"{c} [{r.unit(c)}]" for c in r.columns)


def test_targets_and_library():
    names = {t["name"]: t for t in fchps.targets()}
    assert names["sim1"]["kind"] == "scenario" and names["rc-circuit"]["kind"] == "model"
    assert os.path.samefile(os.path.dirname(names["sim1"]["path"]), fchps.scenario_dir())
    assert fchps.find_target("rc")["kind"] == "system"
    types = fchps.types()
    assert "electrical.Resistor" in types
    info = fchps.type_info("electrical.Resistor")
    assert info["ports"] == {"p": "electrical", "n": "electrical"}
    assert {"key": "R_Ohm", "unit": "Ohm"}.items() <= info["parameters"][0].items()
    assert info["parameters"][0]["required"]
    with pytest.raises(fchps.UsageError, match="electrical.Resistor"):
        fchps.type_info("electrical.Resistr")
    assert fchps.__version__ == fchps.code_version().split("+")[0]


def test_the_command_line_prints_the_project_version(cli):
    status, out, _ = run_cli(cli, "--version")
    assert status == 0 and out.startswith(f"fchps {fchps.__version__}+")
