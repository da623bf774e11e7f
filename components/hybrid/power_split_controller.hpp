// The LQ power split of Di Domenico et al. 2010 (§2.2) as one block: the
// gain-scheduled LQR on the controller's model (power_split.hpp), with the
// paper's weights and limits as a design. The FCHPS schematic and model
// files (hybrid.PowerSplitLQR) build it from this one recipe.
// Inputs x0 = I_conv [A], x1 = SOC [1] (the estimate), s0 = P_load [W],
// s1 = v_st [V]; output u0 = the duty cycle D.
#pragma once

#include <string>
#include <vector>

#include "fchps/components/battery/paper_filter.hpp"
#include "fchps/components/control/lqr_block.hpp"
#include "fchps/components/hybrid/power_split.hpp"
#include "fchps/framework/settings.hpp"

namespace fchps::hybrid {

// Q = diag(q_I_conv, q_soc), R = r_D (eq. 21) and the duty-cycle limits.
struct PowerSplitDesign {
  double soc_ref = 0.8;            // set-point of the state of charge
  double q_I_conv_per_A2 = 10.0;   // the paper's GA result
  double q_soc = 0.143;
  double r_D = 1e6;
  double D_min = 0.05, D_max = 0.95;
};
inline const Fields<PowerSplitDesign>& power_split_fields() {
  static const Fields<PowerSplitDesign> fields = [] {
    using D = PowerSplitDesign;
    Fields<D> f;
    f.real("soc_ref", &D::soc_ref, "1", Range{0, 1, true, true}, "state-of-charge set-point of the LQ split")
        .real("q_I_conv_per_A2", &D::q_I_conv_per_A2, "1/A2", Range::closed(0, 1e12), "Q weight on the converter current")
        .real("q_soc", &D::q_soc, "1", Range::closed(0, 1e12), "Q weight on the state of charge")
        .real("r_D", &D::r_D, "1", Range::above(0, 1e15), "R weight on the duty cycle")
        .real("D_min", &D::D_min, "1", Range::closed(0, 1), "lowest duty cycle")
        .real("D_max", &D::D_max, "1", Range::closed(0, 1), "highest duty cycle");
    f.check([](const D& d, const Where& where) {
      if (!(d.D_min < d.D_max)) where.fail("D_max", "must exceed D_min");
      if (d.q_I_conv_per_A2 == 0 && d.q_soc == 0) where.fail("q_soc", "and q_I_conv_per_A2 are both 0: Q would be zero");
    });
    return f;
  }();
  return fields;
}

class PowerSplitController : public control::LQRBlock<PowerSplitModel> {
 public:
  // s_design: the scheduling point (P_load [W], v_st [V]) of the first gain,
  // designed before the run and checked again at t0.
  PowerSplitController(std::string name, const PowerSplitModel& model, const PowerSplitDesign& d,
                       std::vector<double> s_design, double threshold = 0.01)
      : LQRBlock(std::move(name), with_reference(model, d.soc_ref), weights(d.q_I_conv_per_A2, d.q_soc),
                 Eigen::MatrixXd::Constant(1, 1, d.r_D), 0.0, std::vector<double>{d.D_min},
                 std::vector<double>{d.D_max}, threshold, std::move(s_design)) {}
  std::string type_name() const override { return "hybrid.PowerSplitLQR"; }

 private:
  static PowerSplitModel with_reference(PowerSplitModel m, double soc_ref) {
    m.soc_ref = soc_ref;
    return m;
  }
  static Eigen::MatrixXd weights(double q_I, double q_soc) { return Eigen::Vector2d(q_I, q_soc).asDiagonal(); }
};

// The controller's model of the paper's pack: its OCV table (Fig. 5) and the
// capacity of the filter's cell model (with its model errors), the
// converter inductance L_H [H].
PowerSplitModel paper_pack_split_model(double soc_anchor, const battery::CellModelErrors& errors, double L_H);

}  // namespace fchps::hybrid
