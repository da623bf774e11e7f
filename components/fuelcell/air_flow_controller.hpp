// The air-flow controller of Di Domenico et al. 2010 (§2.1, Fig. 3): the
// compressor motor voltage is a static feed-forward of the stack current
// plus a PI on the compressor flow error,
//   W_cp,ref = n M_O2 (1 + omega_atm) / (4 F x_O2,atm) lambda_ref I_st   (2)
//   v_cm     = v_ff0 + k_ff I_st + Kp e + I,   e = W_cp,ref - W_cp       (16) + PI
//   dI/dt    = Ki e + (v_cm - v_unclamped) / T_t                        (anti-windup)
// with v_cm clamped to [v_min, v_max] (the motor's supply range). Eq. (2)
// is exact at steady state: there the cathode inlet carries the dry-air
// share of W_cp, W_cp / (1 + omega_atm), of which x_O2,atm is oxygen.
// omega_atm and x_O2,atm follow from the same ambient constants as the
// plant (pukrushpan2004), so lambda_O2 -> lambda_ref exactly when W_cp -> W_cp,ref.
//
// PI gains (the paper gives none). From the fuel cell at the B1 point:
// dW_cp/dv_cm = 3.94e-4 kg/(s V) at steady state (fc-steady at 164 and
// 166 V) and the compressor/manifold mode that W_cp follows, the pole near
// -17 1/s (tau_p = 0.06 s; FuelCellLinearization test). A PI whose zero
// cancels that pole, Ki/Kp = 1/tau_p, closes the loop as a first-order lag
// tau_cl = 1 / (G0 Ki); tau_cl = 0.1 s gives Ki = 2.5e4 V s^-1 (kg/s)^-1,
// Kp = 1.5e3 V (kg/s)^-1: well inside the bandwidth the faster modes allow.
#pragma once

#include <cmath>

#include "fchps/components/fuelcell/pukrushpan2004.hpp"
#include "fchps/components/gas/gas_port.hpp"
#include "fchps/components/physical_constants.hpp"
#include "fchps/framework/model.hpp"

namespace fchps::fuelcell {

namespace b1 = pukrushpan2004;

// Compressor flow [kg/s] per ampere of stack current at oxygen ratio 1 (eq. 2),
// with the plant's p_sat correlation (omega_atm).
inline double air_flow_per_ampere(b1::SaturationPressure p_sat_correlation = b1::Choices{}.p_sat) {
  using gas::kMolarMass;
  const double p_v = b1::phi_atm * gas::p_sat(p_sat_correlation, b1::T_atm);
  const double M_dry = b1::y_O2_atm * kMolarMass[gas::O2] + (1.0 - b1::y_O2_atm) * kMolarMass[gas::N2];
  const double omega_atm = kMolarMass[gas::H2O] * p_v / (M_dry * (b1::p_atm - p_v));  // humidity ratio
  const double x_O2 = b1::y_O2_atm * kMolarMass[gas::O2] / M_dry;                    // O2 mass fraction of dry air
  return b1::n_cells * kMolarMass[gas::O2] * (1.0 + omega_atm) / (4.0 * kFaradayConstant * x_O2);
}

// The paper's feed-forward law (16), v_cm = 20.16 V + 0.712 V/A I_st: its one home.
inline constexpr double kFeedForwardOffset_V = 20.16, kFeedForwardSlope_V_per_A = 0.712;
template <class T> T feed_forward_v_cm(const T& I_st_A) {
  return kFeedForwardOffset_V + kFeedForwardSlope_V_per_A * I_st_A;
}

// Eq. (16) as a static function (control::StaticFunction<FeedForward>).
struct FeedForward {
  template <class T> T operator()(const T& I_st_A) const { return feed_forward_v_cm(I_st_A); }
};

class AirFlowController : public Atomic<AirFlowController> {
 public:
  explicit AirFlowController(std::string name, b1::SaturationPressure p_sat_correlation = b1::Choices{}.p_sat)
      : Atomic(std::move(name)),
        W_per_A(air_flow_per_ampere(p_sat_correlation)),
        lambda_ref(*this, "lambda_ref", 2.0, "1", "oxygen excess ratio set-point (eq. 2)", Bounds::positive()),
        v_ff0(*this, "v_ff0", kFeedForwardOffset_V, "V", "feed-forward offset (eq. 16)"),
        k_ff(*this, "k_ff", kFeedForwardSlope_V_per_A, "V/A", "feed-forward slope (eq. 16)"),
        Kp(*this, "Kp", 1.5e3, "V s/kg", "proportional gain on the air-flow error"),
        Ki(*this, "Ki", 2.5e4, "V/kg", "integral gain on the air-flow error", Bounds::positive()),
        v_min(*this, "v_min", 0.0, "V", "lowest motor voltage"),
        v_max(*this, "v_max", 250.0, "V", "highest motor voltage"),
        T_t(*this, "T_t", 0.06, "s", "anti-windup tracking time", Bounds::positive()) {}
  std::string type_name() const override { return "fuelcell.AirFlowController"; }

  RealInput I_st{*this, "I_st"};  // A, stack current
  RealInput W_cp{*this, "W_cp"};  // kg/s, measured compressor flow
  RealOutput v_cm{*this, "v_cm", {.unit = "V", .nominal = 100.0}};
  RealOutput W_cp_ref{*this, "W_cp_ref", {.unit = "kg/s", .nominal = 0.05}};
  Var I = variable("I", {.unit = "V", .nominal = 10.0, .description = "integral part of v_cm"});

  template <class T> void equations(Local<T>& e) const {
    const T I_st_A = e(I_st.u);
    e[reference] = e(W_cp_ref.y) - W_per_A * lambda_ref() * I_st_A;  // (2)
    const T error = e(W_cp_ref.y) - e(W_cp.u);
    const T unclamped = v_ff0() + k_ff() * I_st_A + Kp() * error + e(I);           // (16) + PI
    const T clamped = select(unclamped > v_max(), T(v_max()), select(unclamped < v_min(), T(v_min()), unclamped));
    e[output] = e(v_cm.y) - clamped;
    e[integral] = e.der(I) - (Ki() * error + (clamped - unclamped) / T_t());
  }

 private:
  Eq reference = equation("reference"), output = equation("output"), integral = equation("integral");

 public:
  const double W_per_A;  // air_flow_per_ampere() of the plant's p_sat correlation [kg/(s A)]
  Parameter lambda_ref, v_ff0, k_ff, Kp, Ki, v_min, v_max, T_t;
};

}  // namespace fchps::fuelcell
