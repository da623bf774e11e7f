// The fuel cell domain's component types (components/library.hpp).
#include "fchps/components/fuelcell/air_flow_controller.hpp"
#include "fchps/components/fuelcell/choices.hpp"
#include "fchps/components/fuelcell/fuel_cell_system.hpp"
#include "fchps/components/fuelcell/performance.hpp"
#include "fchps/components/fuelcell/stack.hpp"
#include "fchps/components/library.hpp"

namespace fchps::fuelcell {

namespace {
struct PsatArgs {
  pukrushpan2004::SaturationPressure p_sat = pukrushpan2004::Choices{}.p_sat;
};
Fields<PsatArgs> p_sat_fields() {
  Fields<PsatArgs> f;
  f.choice("p_sat", &PsatArgs::p_sat, choice_names<pukrushpan2004::SaturationPressure>(),
           "water saturation-pressure correlation (nguyen-white: B1)");
  return f;
}
}  // namespace

void register_types(ComponentRegistry& r) {
  r.add("fuelcell.FuelCellSystem",
        "the 9-state PEM fuel cell reactant-flow system (Pukrushpan, Stefanopoulou and Peng 2004): pins p, n; input "
        "v_cm [V]; outputs W_cp, p_sm, v_st, I_st, lambda_O2, P_st, P_cm, P_net, omega_cp",
        choice_fields(), [](const std::string& name, const pukrushpan2004::Choices& c) {
          return std::make_unique<FuelCellSystem>(name, c);
        });
  r.add("fuelcell.AirFlowController",
        "the paper's air-flow control (section 2.1): feed-forward (eq. 16) + PI on the compressor flow; inputs I_st, "
        "W_cp; output v_cm",
        p_sat_fields(), [](const std::string& name, const PsatArgs& a) {
          return std::make_unique<AirFlowController>(name, a.p_sat);
        });
  r.add("fuelcell.Stack", "PEM stack: voltage, reactant and membrane-water flows (pins p, n; gas ports cathode, anode)",
        p_sat_fields(), [](const std::string& name, const PsatArgs& a) {
          return std::make_unique<Stack>(name, pukrushpan2004::n_cells, pukrushpan2004::A_fc_cm2, a.p_sat);
        });
  r.add("fuelcell.OxygenExcessRatio", "lambda_O2 = W_O2,in / W_O2,reacted (inputs W_in, W_rct)", make_as<OxygenExcessRatio>());
}

}  // namespace fchps::fuelcell
