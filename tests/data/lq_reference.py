#!/usr/bin/python3
"""Reference LQ gains of the power split (paper eqs. 22, 25, 26) from SciPy's CARE solver,
independent of fchps's own CARE code. Inputs are the paper pack's OCV at SOC_ref = 0.8 and
its slope (from fchps's OCV table, printed by the model), L = 1 H, Q_max = 10 Ah.
Run: /usr/bin/python3 tests/data/lq_reference.py (needs python3-scipy)."""
import numpy as np
import scipy.linalg as sl

v, dv, L, Q_max = 105.418417155, 15.322893585, 1.0, 36000.0
Q, R = np.diag([10.0, 0.143]), np.array([[1e6]])
for P_load, v_st in [(20e3, 260.0), (40e3, 240.0)]:
    A = np.array([[0.0, -dv / L], [1.0 / Q_max, P_load * dv / (Q_max * v * v)]])  # (22a)
    B = np.array([[v_st / L], [0.0]])                                             # (22b)
    X = sl.solve_continuous_are(A, B, Q, R)                                       # (25)
    K = np.linalg.solve(R, B.T @ X)                                               # (26)
    print(f"P_load {P_load:.0f} W, v_st {v_st:.0f} V: K = [{K[0,0]:.15e}, {K[0,1]:.15e}]")
