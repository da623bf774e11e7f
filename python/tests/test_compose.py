"""Topologies composed in Python: the component registry and the checks of model files."""

import numpy as np
import pytest

import fchps


def rc(R=1e3, C=1e-3, V=10.0):
    m = fchps.Model("rc", "a source charging C through R")
    m.add("source", "electrical.ConstantVoltage", V_V=V)
    m.add("r", "electrical.Resistor", R_Ohm=R)
    m.add("c", "electrical.Capacitor", C_F=C)
    m.add("ground", "electrical.Ground")
    m.connect("source.p", "r.p").connect("r.n", "c.p").connect("c.n", "source.n").connect("source.n", "ground.p")
    m.record("c.v", "r.p.i")
    m.settings(t_end_s=3.0, output_interval_s=0.05, rtol=1e-9, atol=1e-12)
    return m


def test_a_composed_rc_circuit_follows_the_analytic_solution():
    r = rc(R=2e3, C=5e-4).run()
    t, tau = r.time, 2e3 * 5e-4
    assert len(t) == 61 and t[-1] == 3.0
    np.testing.assert_allclose(r["c.v"], 10 * (1 - np.exp(-t / tau)), rtol=1e-7, atol=1e-9)
    np.testing.assert_allclose(r["r.p.i"], 10 / 2e3 * np.exp(-t / tau), rtol=1e-6, atol=1e-12)
    assert r.unit("c.v") == "V" and r.unit("r.p.i") == "A"
    # Charge conservation: the integral of the current is C v (trapezoid rule).
    i = r["r.p.i"]
    q = np.sum(0.5 * (i[1:] + i[:-1]) * np.diff(t))
    assert q == pytest.approx(5e-4 * r["c.v"][-1], rel=1e-3)


def test_settings_override_the_composed_parameters():
    r = rc().run(set={"r.R_Ohm": 500.0, "run.t_end_s": 1.0})
    np.testing.assert_allclose(r["c.v"], 10 * (1 - np.exp(-r.time / 0.5)), rtol=1e-7, atol=1e-9)


def test_the_composition_is_a_model_file(tmp_path, cli):
    """Saved, it runs from the command line to the same numbers."""
    import subprocess
    from conftest import read_summary

    m = rc()
    path = m.save(str(tmp_path / "rc.toml"))
    out = tmp_path / "out"
    p = subprocess.run([cli, "run", path, "--out", str(out)], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    assert read_summary(out)["steps"] == m.run().summary["steps"]


def test_an_unknown_type_is_named_with_the_nearest_and_the_call():
    m = rc()
    m.add("d", "electrical.Diod")
    with pytest.raises(fchps.UsageError) as e:
        m.check()
    text = str(e.value)
    assert "unknown component type 'electrical.Diod'" in text and "electrical.Diode" in text
    assert "add('d', 'electrical.Diod')" in text and "fchps-model-" not in text


def test_a_missing_required_parameter_is_named():
    m = fchps.Model("bad")
    m.add("r", "electrical.Resistor")
    with pytest.raises(fchps.UsageError, match=r"'r' \(electrical.Resistor\) needs R_Ohm \[Ohm\]"):
        m.check()


def test_a_parameter_in_another_unit_is_named():
    m = fchps.Model("bad")
    m.add("r", "electrical.Resistor", R_kOhm=1.0)
    with pytest.raises(fchps.UsageError, match=r"is in Ohm: write r\.R_Ohm"):
        m.check()


def test_an_unknown_port_is_named_with_the_connection():
    m = rc()
    m.connect("r.q", "c.p")
    with pytest.raises(fchps.UsageError, match=r"connect\('r.q', 'c.p'\)"):
        m.check()


def test_a_port_left_unconnected_and_a_missing_ground_are_named():
    m = fchps.Model("open")
    m.add("source", "electrical.ConstantVoltage", V_V=1.0)
    m.add("r", "electrical.Resistor", R_Ohm=1.0)
    m.add("ground", "electrical.Ground")
    m.connect("source.p", "r.p").connect("source.n", "ground.p")
    with pytest.raises(fchps.UsageError, match=r"r\.n"):
        m.check()
    m.leave_open("r.n")
    m.check()  # declared open: accepted

    no_ground = fchps.Model("floating")
    no_ground.add("source", "electrical.ConstantVoltage", V_V=1.0)
    no_ground.add("r", "electrical.Resistor", R_Ohm=1.0)
    no_ground.connect("source.p", "r.p").connect("r.n", "source.n")
    with pytest.raises(fchps.FchpsError, match=r"network \{source.p, source.n, r.p, r.n\} has no reference potential \(add a Ground"):
        no_ground.check()


def test_names_are_checked_when_added():
    m = fchps.Model("m")
    m.add("r", "electrical.Resistor", R_Ohm=1.0)
    with pytest.raises(fchps.UsageError, match="twice"):
        m.add("r", "electrical.Resistor", R_Ohm=1.0)
    with pytest.raises(fchps.UsageError):
        m.add("run", "electrical.Resistor", R_Ohm=1.0)


def test_a_failed_composed_run_keeps_its_partial_result():
    with pytest.raises(fchps.RunError) as caught:
        rc().run(set={"run.max_steps": 3})
    e = caught.value
    assert e.status == "failed" and "IDA_TOO_MUCH_WORK" in e.message
    assert e.result.status == "failed" and e.result.columns == ["c.v", "r.p.i"]
    assert len(e.result) >= 1 and e.result["c.v"][0] == 0.0  # the start, before the failure
    assert "fchps-model-" not in str(e)  # the temporary file is not named
