// Compiled serial N_Vector kernels for IDA's hot vector operations.
//
// Debian 12 builds SUNDIALS 6.4.1 without optimisation: its serial vector
// loops run at about 20 instructions per element, and they were half of the
// instructions of an FCHPS run (callgrind: linear sums 28 %, weighted RMS
// norms 12 %, scalings 12 %). install_fast_serial_ops replaces those entries
// of a serial vector's operation table with loops compiled here, and adds a
// one-pass linear combination of several vectors (SUNDIALS' generic one
// makes a pass per vector: IDA's predictor and interpolation); IDA's own
// vectors are clones and inherit the table. Every case but the weighted norm
// does the arithmetic that SUNDIALS' serial kernels document (the same
// products and sums, in the same order, no reassociation), so results are
// bit-identical; the norm sums by partial sums (round-off apart). The
// element-wise kernels also come in an AVX2 version, picked at load time
// where the processor has it (the same arithmetic, twice the lanes).
#pragma once

#include <nvector/nvector_serial.h>

namespace fchps {

void install_fast_serial_ops(N_Vector v);

// No NaN and no infinity among x[0..n-1] (a loop without an early exit,
// which vectorises: a residual is finite far more often than not).
bool all_finite(const double* x, long n);

// w_i = 1 / (rtol |y_i| + atol_i), IDA's error weights for a scalar rtol and
// a vector atol, in one pass with the arithmetic of IDA's three; false if a
// denominator is not positive.
bool error_weights(double rtol, N_Vector y, N_Vector atol, N_Vector w);

// How many x[i] lie outside [lo[i], hi[i]]; a NaN is outside every range.
long count_outside(const double* x, const double* lo, const double* hi, long n);

}  // namespace fchps
