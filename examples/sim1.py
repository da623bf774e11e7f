#!/usr/bin/env python3
"""The paper's simulation 1 from Python, with two settings overridden.

Runs sim1 with the battery starting at 60 % SOC and the EKF sampling every
0.5 s (the same keys as `fchps run sim1 --set ...`), then draws the oxygen
excess ratio lambda_O2 and the SOC (the cell's and the filter's estimate)
with matplotlib into a PNG file.

    PYTHONPATH=build/release/python /usr/bin/python3 examples/sim1.py [out.png]
"""

import sys

import matplotlib

matplotlib.use("Agg")  # files only, no display needed
import matplotlib.pyplot as plt

import fchps


def main(png="sim1.png"):
    r = fchps.run("sim1", set={"battery.cell.soc0": 0.6, "ekf.sample_time_s": 0.5})
    t = r.time
    fig, (top, bottom) = plt.subplots(2, 1, sharex=True, figsize=(8, 6))
    top.plot(t, r["fc.lambda_O2"])
    top.axhline(2.0, color="grey", linestyle=":", linewidth=1)
    top.set_ylabel(f"lambda_O2 [{r.unit('fc.lambda_O2')}]")
    bottom.plot(t, 100 * r["battery.soc"], label="SOC (cell)")
    bottom.plot(t, 100 * r["ekf.soc"], "--", label="SOC (EKF estimate)")
    bottom.set_ylabel("SOC [%]")
    bottom.set_xlabel("t [s]")
    bottom.legend()
    top.set_title(f"sim1: SOC {r.figures['soc_start']:.3f} -> {r.figures['soc_final']:.4f}, "
                  f"{r.stats['steps']} steps, {r.stats['wall_time_s']:.2f} s")
    fig.tight_layout()
    fig.savefig(png, dpi=120)
    print(f"wrote {png}: final SOC {r.figures['soc_final']:.6f}")


if __name__ == "__main__":
    main(*sys.argv[1:])
