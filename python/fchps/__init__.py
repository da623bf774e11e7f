"""fchps: acausal component models solved as one sparse DAE (SUNDIALS IDA + KLU).

Run a scenario, a model file or a built-in system exactly as ``fchps run``
does, with the same keys and units as ``--set``, and get the recorded
columns as NumPy arrays::

    import fchps
    r = fchps.run("sim1", set={"run.t_end_s": 100, "ekf.sample_time_s": 0.5})
    r.time, r["battery.soc"], r.unit("battery.soc"), r.summary["soc_final"]

Compose a topology from the component library (the same registry and the
same checks as model files) with :class:`Model`; run the studies with
:func:`robustness`, :func:`tune` and the ``sweep_*`` functions.

Errors: :class:`UsageError` (bad input, a ``ValueError``), :class:`ModelError`
(a model that cannot be flattened), :class:`RunError` (a run that did not end
ok; its ``result`` keeps the rows before the failure), :class:`OutputError`.
"""

from __future__ import annotations

import json
import math
import os
import re
import tempfile

from ._fchps import (  # noqa: F401  (the public API)
    FchpsError,
    ModelError,
    OutputError,
    Result,
    RunError,
    Scenario,
    UsageError,
    __version__,
    check,
    code_version,
    find_target,
    model_dir,
    robustness,
    run,
    scenario_dir,
    sweep_merge,
    sweep_plan,
    sweep_run,
    targets,
    tune,
    type_info,
    types,
)

__all__ = [
    "FchpsError", "ModelError", "OutputError", "Result", "RunError", "Scenario", "UsageError", "Model",
    "__version__", "check", "code_version", "find_target", "model_dir", "robustness", "run", "scenario_dir",
    "sweep_merge", "sweep_plan", "sweep_run", "targets", "tune", "type_info", "types",
]

_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")


def _toml_value(value) -> str:
    """A Python value as a TOML value (numbers exactly: repr round-trips a double)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float) or hasattr(value, "__float__") and not isinstance(value, str):
        if hasattr(value, "dtype") and getattr(value.dtype, "kind", "") == "b":
            return "true" if bool(value) else "false"
        x = float(value)
        if math.isnan(x):
            return "nan"
        if math.isinf(x):
            return "inf" if x > 0 else "-inf"
        return repr(x)
    if isinstance(value, str):
        return json.dumps(value)  # a TOML basic string: JSON's escapes are TOML's
    if isinstance(value, dict):
        return "{ " + ", ".join(f"{_toml_key(k)} = {_toml_value(v)}" for k, v in value.items()) + " }"
    if hasattr(value, "__iter__"):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    raise UsageError(f"cannot write a value of type {type(value).__name__} into a model")


def _toml_key(key: str) -> str:
    """A key, dotted keys kept as paths ("cell.soc0"), other characters quoted."""
    parts = str(key).split(".")
    return ".".join(p if _NAME.match(p) else json.dumps(p) for p in parts)


class Model:
    """A topology composed from the component library in Python.

    It is a model file written by code: instances by library type with their
    parameters (the unit in each key, ``R_Ohm=1e3``), the netlist, the
    outputs, roles and run settings. It is built by the same component
    registry as model files, so every mistake is refused with the same
    message (an unknown type or key with the nearest, a key in the wrong
    unit, a missing required parameter, an unknown port, a port connected to
    nothing, a network without a ground), raised as :class:`UsageError` and
    naming the call that wrote it::

        m = fchps.Model("rc")
        m.add("source", "electrical.ConstantVoltage", V_V=10.0)
        m.add("r", "electrical.Resistor", R_Ohm=1e3)
        m.add("c", "electrical.Capacitor", C_F=1e-3)
        m.add("ground", "electrical.Ground")
        m.connect("source.p", "r.p").connect("r.n", "c.p").connect("c.n", "source.n").connect("source.n", "ground.p")
        m.record("c.v")
        r = m.run(set={"run.t_end_s": 5})
    """

    def __init__(self, name: str = "model", description: str = ""):
        """A model called ``name`` (its file's stem when saved), with an optional description."""
        if not _NAME.match(name):
            raise UsageError(f"model name '{name}': use letters, digits and '_'")
        self.name = name
        self.description = description
        self._parts: list[tuple[str, str, str, dict]] = []  # (name, "type" or "model", type or path, values)
        self._connections: list[tuple[str, str]] = []
        self._record: list[str] = []
        self._ports: dict[str, str] = {}
        self._open: list[str] = []
        self._roles: dict[str, list[str]] = {}
        self._run: dict = {}

    # ------------------------------------------------------------ composing
    def add(self, name: str, type: str, parameters: dict | None = None, **values) -> "Model":
        """Adds an instance of a library type (see :func:`types`), with its
        structural arguments and parameters by key, the unit in the name
        (``R_Ohm=1e3``; keys with dots in the ``parameters`` dict). Returns the model."""
        self._add_part(name, "type", type, parameters, values)
        return self

    def include(self, name: str, model_file: str, parameters: dict | None = None, **values) -> "Model":
        """Adds a model file as a part (a sub-model), its keys overridden by ``values``. Returns the model."""
        self._add_part(name, "model", os.path.abspath(model_file), parameters, values)
        return self

    def _add_part(self, name, kind, what, parameters, values):
        if not _NAME.match(name) or name in ("model", "run", "roles", "addon"):
            raise UsageError(f"instance name '{name}': use letters, digits and '_' (not model, run, roles, addon)")
        if any(p[0] == name for p in self._parts):
            raise UsageError(f"instance '{name}' is added twice")
        merged = dict(parameters or {})
        merged.update(values)
        self._parts.append((name, kind, what, merged))

    def connect(self, a: str, b: str) -> "Model":
        """Connects two ports, each written ``<instance>.<port>``. Returns the model."""
        self._connections.append((str(a), str(b)))
        return self

    def record(self, *names: str) -> "Model":
        """Adds outputs: variables and observables by name or glob ("c.v", "cell.*"). Returns the model."""
        self._record.extend(names)
        return self

    def expose(self, outer: str, inner: str) -> "Model":
        """Gives an inner port an outer name, for use of the saved file as a part. Returns the model."""
        self._ports[outer] = inner
        return self

    def leave_open(self, port: str) -> "Model":
        """Declares a physical port unconnected on purpose (its flows are then zero). Returns the model."""
        self._open.append(port)
        return self

    def role(self, name: str, *columns: str) -> "Model":
        """Says what a signal is, for the summary figures ("soc", "lambda_O2", "bus.in.battery"). Returns the model."""
        self._roles[name] = list(columns)
        return self

    def settings(self, **run) -> "Model":
        """Run settings of the model's [run] table (t_end_s=5, output_interval_s=0.05, rtol=1e-8, init="steady").
        Returns the model."""
        self._run.update(run)
        return self

    # ------------------------------------------------------------ as a file
    def _text(self):
        lines: list[str] = []
        where: dict[int, str] = {}

        def emit(text, label=None):
            lines.append(text)
            if label:
                where[len(lines)] = label

        emit("[model]", f"Model('{self.name}')")
        emit(f"name = {_toml_value(self.name)}", f"Model('{self.name}')")
        if self.description:
            emit(f"description = {_toml_value(self.description)}", f"Model('{self.name}')")
        emit("connect = [")
        for a, b in self._connections:
            emit(f"  [{_toml_value(a)}, {_toml_value(b)}],", f"connect('{a}', '{b}')")
        emit("]")
        if self._record:
            emit(f"record = {_toml_value(self._record)}", f"record({', '.join(map(repr, self._record))})")
        if self._open:
            emit(f"open = {_toml_value(self._open)}", "leave_open(...)")
        if self._ports:
            emit(f"ports = {_toml_value(self._ports)}", "expose(...)")
        for name, kind, what, values in self._parts:
            call = f"add('{name}', '{what}')" if kind == "type" else f"include('{name}', '{what}')"
            emit("")
            emit(f"[{name}]", call)
            emit(f"{kind} = {_toml_value(what)}", call)
            for key, value in values.items():
                emit(f"{_toml_key(key)} = {_toml_value(value)}", f"{call}: {key}")
        if self._roles:
            emit("")
            emit("[roles]", "role(...)")
            for key, columns in self._roles.items():
                emit(f"{_toml_key(key)} = {_toml_value(columns)}", f"role('{key}')")
        if self._run:
            emit("")
            emit("[run]", "settings(...)")
            for key, value in self._run.items():
                emit(f"{_toml_key(key)} = {_toml_value(value)}", f"settings({key}=...)")
        return "\n".join(lines) + "\n", where

    def toml(self) -> str:
        """The model as the text of a model file (what :meth:`save` writes)."""
        return self._text()[0]

    def save(self, path: str) -> str:
        """Writes the model file (``fchps run path`` then runs the same model) and returns the path."""
        with open(path, "w", encoding="utf-8") as f:
            f.write(self.toml())
        return path

    # ------------------------------------------------------------ running
    def _call(self, action):
        text, where = self._text()
        with tempfile.TemporaryDirectory(prefix="fchps-model-") as folder:
            path = os.path.join(folder, self.name + ".toml")
            with open(path, "w", encoding="utf-8") as f:
                f.write(text)
            try:
                return action(path)
            except (UsageError, ModelError, RunError) as e:
                raise _retold(e, path, where, self.name) from None

    def check(self, set: dict | None = None, record: list[str] | None = None) -> None:
        """Checks the model and the settings without running: raises UsageError naming the call at fault."""
        self._call(lambda path: check(path, set, record))

    def run(self, set: dict | None = None, record: list[str] | None = None, out: str | None = None,
            check: bool = True) -> Result:
        """Runs the model like :func:`run` runs a model file (settings by key, e.g. ``{"r.R_Ohm": 2200,
        "run.t_end_s": 5}``) and returns the Result; RunError (with the partial result) if it does not end ok
        and check is true."""
        return self._call(lambda path: run(path, set, record, out, check))

    def __repr__(self):
        return f"<fchps.Model {self.name}: {len(self._parts)} parts, {len(self._connections)} connections>"


def _retold(error, path, where, name):
    """The same error with the temporary file's positions told as the calls that wrote them."""

    def at(match):
        line = int(match.group(1))
        return f"model '{name}', {where.get(line, 'line ' + str(line))}"

    message = re.sub(re.escape(path) + r":(\d+)(?::\d+)?", at, str(error)).replace(path, f"model '{name}'")
    new = type(error)(message)
    for attribute in ("result", "status", "message"):
        if hasattr(error, attribute):
            setattr(new, attribute, getattr(error, attribute))
    return new
