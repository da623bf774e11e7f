// The gas domain's component types (components/library.hpp).
#include "fchps/components/fuelcell/choices.hpp"
#include "fchps/components/gas/boundaries.hpp"
#include "fchps/components/gas/compressor.hpp"
#include "fchps/components/gas/conditioning.hpp"
#include "fchps/components/gas/restrictions.hpp"
#include "fchps/components/gas/sensors.hpp"
#include "fchps/components/gas/volumes.hpp"
#include "fchps/components/library.hpp"

namespace fchps::gas {

namespace {
namespace b1 = fuelcell::pukrushpan2004;
struct PsatArgs {
  b1::SaturationPressure p_sat = b1::Choices{}.p_sat;
};
Fields<PsatArgs> p_sat_fields() {
  Fields<PsatArgs> f;
  f.choice("p_sat", &PsatArgs::p_sat, fuelcell::choice_names<b1::SaturationPressure>(),
           "water saturation-pressure correlation (nguyen-white: B1)");
  return f;
}
struct MoistArgs {
  bool holds_O2 = true, holds_N2 = true, holds_H2 = false;
  b1::SaturationPressure p_sat = b1::Choices{}.p_sat;
};
}  // namespace

void register_types(ComponentRegistry& r) {
  r.add("gas.Ambient", "ambient air: fixed pressure, temperature, humidity (port)", p_sat_fields(),
        [](const std::string& name, const PsatArgs& a) {
          return std::make_unique<Ambient>(name, b1::p_atm, b1::T_atm, b1::phi_atm, b1::y_O2_atm, a.p_sat);
        });
  // The gas parts take no defaults: they are built here with the values of
  // the fuel cell's parameter set (pukrushpan2004.hpp), as FuelCellSystem builds them.
  r.add("gas.HydrogenTank", "hydrogen supply at fixed pressure and temperature (port)",
        make_as<HydrogenTank>(b1::p_H2_tank, b1::T_st));
  r.add("gas.IsothermalVolume", "isothermal volume of moist air: one pressure state (port)",
        make_as<IsothermalVolume>(b1::V_rm, b1::T_st, b1::reference_state::p_rm, b1::R_a, b1::y_O2_atm, 0.0));
  r.add("gas.ManifoldVolume", "adiabatic manifold: pressure and mass states (port)", p_sat_fields(),
        [](const std::string& name, const PsatArgs& a) {
          const double y_v = b1::phi_atm * p_sat(a.p_sat, b1::T_atm) / b1::p_atm;  // ambient air's vapour
          return std::make_unique<ManifoldVolume>(name, b1::V_sm, b1::reference_state::p_sm, b1::reference_state::m_sm,
                                                  b1::gamma, b1::R_a, b1::y_O2_atm, y_v);
        });
  Fields<MoistArgs> moist;
  moist.flag("holds_O2", &MoistArgs::holds_O2, "the volume holds oxygen")
      .flag("holds_N2", &MoistArgs::holds_N2, "the volume holds nitrogen")
      .flag("holds_H2", &MoistArgs::holds_H2, "the volume holds hydrogen")
      .choice("p_sat", &MoistArgs::p_sat, fuelcell::choice_names<b1::SaturationPressure>(),
              "water saturation-pressure correlation (nguyen-white: B1)");
  r.add("gas.MoistVolume", "isothermal volume with species masses and liquid water (cathode, anode)", moist,
        [](const std::string& name, const MoistArgs& a) {
          return std::make_unique<MoistVolume>(name, std::array<bool, 3>{a.holds_O2, a.holds_N2, a.holds_H2}, b1::V_ca,
                                               b1::T_st,
                                               std::array<double, 4>{b1::reference_state::m_O2, b1::reference_state::m_N2,
                                                                     0.0, b1::reference_state::m_w_ca},
                                               a.p_sat);
        })
      .examples = {{{"holds_O2", "false"}, {"holds_N2", "false"}, {"holds_H2", "true"}}};
  r.add("gas.LinearOrifice", "flow k (p_a - p_b) (ports a, b)", make_as<LinearOrifice>(b1::k_ca_out));
  r.add("gas.Nozzle", "compressible nozzle, choked or not (ports a, b)",
        make_as<Nozzle>(b1::C_D_rm, b1::A_T_rm, b1::gamma, b1::R_nozzle));
  r.add("gas.ProportionalValve", "anode supply valve: flow K1 (K2 p_ref - p_b) (ports a, b; input p_ref)", p_sat_fields(),
        [](const std::string& name, const PsatArgs& a) {
          return std::make_unique<ProportionalValve>(name, b1::K1, b1::K2, b1::phi_an_in, a.p_sat);
        });
  r.add("gas.Cooler", "ideal cooler to T_out (ports a, b)", make_as<Cooler>(b1::T_st));
  r.add("gas.Humidifier", "ideal humidifier to phi_des at T_out (ports a, b)", p_sat_fields(),
        [](const std::string& name, const PsatArgs& a) {
          return std::make_unique<Humidifier>(name, b1::phi_des, b1::T_st, a.p_sat);
        });
  r.add("gas.Compressor", "centrifugal compressor (ports a, b; flange)",
        make_as<Compressor>(b1::compressor_constants(), b1::compressor_map, b1::reference_state::omega_cp));
  r.add("gas.PressureSensor", "signal p = the port's total pressure", make_as<PressureSensor>());
  r.add("gas.MassFlowSensor", "signals of the mass flows through the sensor (ports a, b)", make_as<MassFlowSensor>());
}

}  // namespace fchps::gas
