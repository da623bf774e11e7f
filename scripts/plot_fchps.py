#!/usr/bin/python3
"""Plot one fchps simulation output directory as the paper's figures.

Di Domenico, Speltino, Fiengo, "Power Split Strategy for Fuel Cell Hybrid
Electric System", Oil & Gas Sci. Tech. 2010, Figs. 6-14.

    /usr/bin/python3 scripts/plot_fchps.py RESULTS_DIR [--title "Simulation 1"] [--zoom T0 T1]

Reads RESULTS_DIR/results.csv (header of column names, optionally with units
as "name [unit]", first column `time`; lines starting with '#' are skipped)
and, if present, RESULTS_DIR/summary.json (its "scenario" goes into the
titles). Writes power_request.png, lambda_soc.png, power_split.png,
stack_current_air_flow.png, converter.png and figures.md into RESULTS_DIR
(and soc_sensitivity.png for a run with ekf.sensitivity = 1), and
prints each written path. A figure or curve whose column is missing is left
out with a line "skipped <figure>: missing column <name>".

Exit codes: 0 ok; 2 if results.csv is missing, has no `time` column or no
data rows. Needs numpy and matplotlib (Debian's /usr/bin/python3).
"""
import argparse
import csv
import json
import os
import re
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

SOC_TARGET = 80.0   # [%] power split SOC set point
LAMBDA_TARGET = 2.0  # oxygen excess ratio set point
KW, PCT, GS = 1e-3, 100.0, 1e3  # W -> kW, [-] -> %, kg/s -> g/s

CAPTIONS = {
    "power_request.png": "Requested and supplied load power (paper Figs. 7/8).",
    "lambda_soc.png": "Oxygen excess ratio and battery SOC, EKF vs full-order model, with zoom "
                      "against the cathode solid-SOC band (paper Figs. 9/12, also Fig. 6).",
    "power_split.png": "The sources' power into the bus (by the system's roles) and the load; SOC against the 80 % target "
                       "(paper Figs. 10/13).",
    "stack_current_air_flow.png": "Stack current and compressor air flow, measured vs reference "
                                  "(paper Figs. 11/14).",
    "converter.png": "DC/DC converter duty cycle and current; battery voltage and current "
                     "(no paper counterpart; converter and battery diagnostics).",
    "soc_sensitivity.png": "Sensitivity of the SOC estimate to the filter model's Table 2 parameters, "
                           "d SOC_hat / d ln p by AD (beyond the paper; addon.soc_sensitivity = true).",
}
TABLE2 = ["c_smax_p", "c_smax_n", "D_s_n", "a_s_p", "a_s_n", "A"]


def load_csv(path):
    """Return {column name without unit: float array}; bad cells become NaN."""
    with open(path, newline="") as f:
        lines = [ln for ln in f if ln.strip() and not ln.lstrip().startswith("#")]
    rows = list(csv.reader(lines))
    if not rows:
        return {}, 0
    names = [re.sub(r"\s*\[[^\]]*\]\s*$", "", h.strip()) for h in rows[0]]
    data = np.full((len(rows) - 1, len(names)), np.nan)
    for r, row in enumerate(rows[1:]):
        for c, cell in enumerate(row[:len(names)]):
            try:
                data[r, c] = float(cell)
            except ValueError:
                pass
    return {n: data[:, c] for c, n in enumerate(names)}, len(rows) - 1


class Plotter:
    def __init__(self, outdir, data, nrows, title, roles):
        self.outdir, self.d, self.title = outdir, data, title
        self.t = data["time"]
        self.style = {"marker": "o"} if nrows == 1 else {}
        self.written = []
        # What the columns are comes from the system's roles (summary.json);
        # the paper's FCHPS names are the fallback for older results.
        self.roles = roles or {}
        self.lam = self.role("lambda_O2", "fc.lambda_O2")
        self.soc = self.role("soc", "battery.soc")
        self.soc_est = self.role("soc.estimate", "ekf.soc")
        self.load = self.labelled("bus.out.") or {"load": ["load.P"]}
        self.supply = self.labelled("bus.in.") or {"converter": ["converter.P_out"], "battery": ["battery.P"]}

    def role(self, name, fallback):
        names = self.roles.get(name)
        return names[0] if names else fallback

    def labelled(self, prefix):
        return {k[len(prefix):]: v for k, v in self.roles.items() if k.startswith(prefix)}

    def summed(self, groups):
        cols = [c for names in groups.values() for c in names]
        if not all(c in self.d for c in cols):
            return None
        return sum(self.d[c] for c in cols)

    def have(self, fig, *cols):
        """True if all cols exist; otherwise print one skip line per missing column."""
        missing = [c for c in cols if c not in self.d]
        for c in missing:
            print(f"skipped {fig}: missing column {c}")
        return not missing

    def finish(self, fig, axes, name):
        for ax in axes:
            ax.grid(True, alpha=0.4)
            if ax.get_legend_handles_labels()[0]:
                ax.legend(loc="best", fontsize="small")
        axes[-1].set_xlabel("Time [s]")
        if self.title:
            fig.suptitle(self.title)
        fig.tight_layout()
        path = os.path.join(self.outdir, name)
        fig.savefig(path, dpi=120)
        plt.close(fig)
        self.written.append(name)
        print(path)

    def panels(self, name, specs, ncols=1):
        """specs: list of (ylabel, [(col, label, scale, style kw)], extra(ax) or None).
        Panels without any drawable curve are dropped; no panel left: no figure."""
        present = [s for s in specs if any(c[0] in self.d for c in s[1])]
        for s in specs:
            for c in s[1]:
                if c[0] not in self.d:
                    self.have(name, c[0])
        if not present:
            return
        n = len(present)
        rows = -(-n // ncols)
        fig, axes = plt.subplots(rows, min(ncols, n), sharex=True, squeeze=False,
                                 figsize=(9 if ncols == 1 else 12, 2.8 * rows + 0.8))
        axes = list(axes.flat)
        for ax in axes[n:]:
            ax.set_visible(False)
        for ax, (ylabel, curves, extra) in zip(axes, present):
            for col, label, scale, kw in curves:
                if col in self.d:
                    ax.plot(self.t, self.d[col] * scale, label=label, **{**self.style, **kw})
            if extra:
                extra(ax)
            ax.set_ylabel(ylabel)
        for ax in axes[max(0, n - ncols):n]:
            ax.set_xlabel("Time [s]")
        self.finish(fig, axes[:n], name)

    # --- figures ---------------------------------------------------------
    def power_request(self):
        name = "power_request.png"
        load = self.summed(self.load)
        if load is None:
            print(f"skipped {name}: missing load columns {self.load}")
            return
        fig, ax = plt.subplots(figsize=(9, 4))
        ax.plot(self.t, load * KW, label="Power request", lw=2, **self.style)
        supply = self.summed(self.supply)
        if supply is not None:
            ax.plot(self.t, supply * KW, "--", label="Power supply (" + " + ".join(self.supply) + ")", **self.style)
        ax.set_ylabel("Power [kW]")
        self.finish(fig, [ax], name)

    def lambda_soc(self, zoom):
        name = "lambda_soc.png"
        has_lam = self.have(name, self.lam)
        soc_cols = [c for c in (self.soc_est, self.soc) if self.have(name, c)]
        band = self.have(name, "battery.soc_solid_min", "battery.soc_solid_max")
        if not has_lam and not soc_cols:
            return
        t = self.t
        if zoom is None:
            t0 = np.nanmin(t)
            zoom = (t0, t0 + 0.2 * (np.nanmax(t) - t0))
        inz = (t >= zoom[0]) & (t <= zoom[1])
        do_zoom = bool(soc_cols) and inz.sum() >= 2
        if soc_cols and not do_zoom:
            print(f"skipped {name} zoom: fewer than 2 rows in [{zoom[0]:g}, {zoom[1]:g}] s")
        n = has_lam + bool(soc_cols) + do_zoom
        fig = plt.figure(figsize=(9, 2.9 * n + 0.8))
        gs = fig.add_gridspec(n, 1)
        axes, main = [], None
        if has_lam:
            main = ax = fig.add_subplot(gs[len(axes)])
            ax.plot(t, self.d[self.lam], label="λ$_{O2}$", **self.style)
            ax.axhline(LAMBDA_TARGET, color="k", ls="--", lw=1, label="Target λ$_{O2}$ = 2")
            ax.set_ylabel("Oxygen excess ratio λ$_{O2}$ [-]")
            axes.append(ax)
        labels = {self.soc_est: ("EKF SOC", "C0", "-"), self.soc: ("Full-order model SOC", "C1", "--")}

        def soc_panel(ax, mask):
            if band:
                ax.fill_between(t[mask], self.d["battery.soc_solid_min"][mask] * PCT,
                                self.d["battery.soc_solid_max"][mask] * PCT, color="C2", alpha=0.25,
                                label="Cathode solid SOC min-max")
            for c in soc_cols:
                lab, col, ls = labels[c]
                ax.plot(t[mask], self.d[c][mask] * PCT, ls, color=col, label=lab, **self.style)
            ax.set_ylabel("SOC [%]")

        if soc_cols:
            ax = fig.add_subplot(gs[len(axes)], sharex=main)
            soc_panel(ax, np.ones_like(t, dtype=bool))
            if do_zoom:
                ax.axvspan(zoom[0], zoom[1], color="grey", alpha=0.12, label="Zoom window")
            axes.append(ax)
        for ax in axes[:-1]:
            ax.tick_params(labelbottom=False)
        if do_zoom:
            axes[-1].set_xlabel("Time [s]")
            ax = fig.add_subplot(gs[len(axes)])
            soc_panel(ax, inz)
            ax.set_title(f"Zoom {zoom[0]:g}-{zoom[1]:g} s", fontsize="medium")
            axes.append(ax)
        self.finish(fig, axes, name)

    def power_split(self):
        soc_extra = lambda ax: ax.axhline(SOC_TARGET, color="k", ls="--", lw=1, label="Target SOC 80 %")
        sources = [(names[0], f"{label} power", KW, {}) for label, names in self.supply.items()]
        loads = [(names[0], f"{label} power", KW, {"color": "grey", "ls": ":"}) for label, names in self.load.items()]
        self.panels("power_split.png", [
            ("Power [kW]", sources + loads, None),
            ("SOC [%]", [(self.soc, "Full-order model SOC", PCT, {}),
                         (self.soc_est, "EKF SOC", PCT, {"ls": "--"})], soc_extra),
        ])

    def stack_current_air_flow(self):
        self.panels("stack_current_air_flow.png", [
            ("Stack current I$_{st}$ [A]", [("fc.I_st", "Stack current", 1.0, {})], None),
            ("Air flow W$_{cp}$ [g/s]", [("fc.W_cp", "Measured", GS, {}),
                                        ("air_ctrl.W_cp_ref", "Reference", GS, {"ls": "--"})], None),
        ])

    def converter(self):
        self.panels("converter.png", [
            ("Duty cycle D [-]", [("converter.D", "Duty cycle", 1.0, {})], None),
            ("Converter current I$_{conv}$ [A]", [("converter.I_conv", "I$_{conv}$", 1.0, {"color": "C1"})], None),
            ("Battery voltage [V]", [("battery.v", "Battery voltage", 1.0, {"color": "C2"})], None),
            ("Battery current [A]", [("battery.i", "Battery current (+ discharge)", 1.0, {"color": "C3"})],
             lambda ax: ax.axhline(0, color="k", lw=0.8)),
        ], ncols=2)

    def soc_sensitivity(self):
        """Only for runs with addon.soc_sensitivity = true (no skip lines otherwise)."""
        cols = [f"ekf_sensitivity.dsoc_dln_{p}" for p in TABLE2]
        if not all(c in self.d for c in cols):
            return
        fig, ax = plt.subplots(figsize=(9, 4))
        for p, col, ls in zip(TABLE2, cols, ["-", "-", "-", ":", ":", "-"]):
            ax.plot(self.t, 100 * self.d[col], ls=ls, label=p, **self.style)
        ax.axhline(0, color="k", lw=0.8)
        ax.set_ylabel("100 dSOC$_{est}$/d ln p [SOC %]")
        self.finish(fig, [ax], "soc_sensitivity.png")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("results_dir")
    ap.add_argument("--title", default="", help='figure title, e.g. "Simulation 1"')
    ap.add_argument("--zoom", nargs=2, type=float, metavar=("T0", "T1"),
                    help="SOC zoom window [s] (default: first 20 %% of the run)")
    a = ap.parse_args()

    csv_path = os.path.join(a.results_dir, "results.csv")
    if not os.path.isfile(csv_path):
        print(f"error: {csv_path} not found", file=sys.stderr)
        return 2
    data, nrows = load_csv(csv_path)
    if "time" not in data:
        print(f"error: {csv_path} has no 'time' column", file=sys.stderr)
        return 2
    if nrows == 0:
        print(f"error: {csv_path} has no data rows", file=sys.stderr)
        return 2

    title = a.title
    summary = {}
    summary_path = os.path.join(a.results_dir, "summary.json")
    if os.path.isfile(summary_path):
        try:
            with open(summary_path) as f:
                summary = json.load(f)
        except (OSError, ValueError):
            summary = {}
        scenario = summary.get("scenario") if isinstance(summary, dict) else None
        if scenario:
            title = f"{title} ({scenario})" if title else str(scenario)

    zoom = tuple(sorted(a.zoom)) if a.zoom else None
    roles = summary.get("roles") if isinstance(summary, dict) else None
    p = Plotter(a.results_dir, data, nrows, title, roles if isinstance(roles, dict) else None)
    p.power_request()
    p.lambda_soc(zoom)
    p.power_split()
    p.stack_current_air_flow()
    p.converter()
    p.soc_sensitivity()

    md = os.path.join(a.results_dir, "figures.md")
    with open(md, "w") as f:
        f.write(f"# Figures{': ' + title if title else ''}\n\n")
        for name in p.written:
            f.write(f"- `{name}`: {CAPTIONS[name]}\n")
    print(md)
    return 0


if __name__ == "__main__":
    sys.exit(main())
