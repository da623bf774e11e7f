// The 9-state PEM fuel cell reactant-flow system of Pukrushpan, Peng and
// Stefanopoulou (docs/references/fuel-cell.md §1; the § below are its
// sections), composed from gas-domain parts:
//
//   ambient -> compressor -> supply manifold -> orifice k_sm,out -> cooler
//     -> humidifier (at p_sm, tap on the manifold) -> flow sensor ca_in
//     -> cathode -> orifice k_ca,out -> flow sensor ca_exh -> return
//     manifold -> nozzle -> ambient
//   H2 tank -> proportional valve (p_ref = p_sm) -> flow sensor an_in -> anode
//   stack between cathode and anode (reactions, membrane water, voltage)
//   DC motor (v_cm) + shaft inertia J_cp -> compressor flange
//
// The nine states emerge from the parts: cathode m_O2, m_N2, m_w (ca.*),
// anode m_H2, m_w (an.*), shaft w, supply manifold p and m (sm.*), return
// manifold p (rm.p). Outer ports: stack pins p, n; input v_cm [V]; outputs
// W_cp [kg/s], p_sm [Pa], v_st [V], I_st [A], lambda_O2 [1], P_st, P_cm, P_net [W],
// omega_cp [rad/s].
//
// The stack temperature is one parameter, T_st [K] ("fc.T_st"), that every
// isothermal part reads (cathode, anode, return manifold, cooler and
// humidifier outlets, H2 supply; the stack takes it from its ports). The
// uncertain items (p_sat correlation, compressor efficiency) are named
// choices of the parameter set (pukrushpan2004::Choices, default B1), fixed
// when the system is built.
#pragma once

#include "fchps/components/control/math.hpp"
#include "fchps/components/electrical/basic.hpp"
#include "fchps/components/electrical/sensors.hpp"
#include "fchps/components/electrical/sources.hpp"
#include "fchps/components/fuelcell/performance.hpp"
#include "fchps/components/fuelcell/stack.hpp"
#include "fchps/components/gas/boundaries.hpp"
#include "fchps/components/gas/compressor.hpp"
#include "fchps/components/gas/conditioning.hpp"
#include "fchps/components/gas/restrictions.hpp"
#include "fchps/components/gas/sensors.hpp"
#include "fchps/components/gas/volumes.hpp"
#include "fchps/components/rotational/basic.hpp"
#include "fchps/components/rotational/dc_motor.hpp"
#include "fchps/components/rotational/sensors.hpp"

namespace fchps::fuelcell {

class FuelCellSystem : public Composite {
 public:
  explicit FuelCellSystem(std::string name, b1::Choices choices = {})
      : Composite(std::move(name)),
        choices_(choices),
        // 0-100 C: the range of the p_sat correlations (and catches a T_st given in deg C).
        T_st(*this, "T_st", b1::T_st, "K", "stack temperature (isothermal parts, §1.1)", Bounds::range(273.15, 373.15)) {
    namespace rs = b1::reference_state;
    const b1::SaturationPressure p_sat = choices.p_sat;  // every part that evaluates p_sat(T)
    // Parts. Volumes and boundaries come first: components start in the
    // order they were added, and the zero-volume elements and flow elements
    // take their start guesses from the volume states next to them
    // (gas::start_same_state, gas::start_explicit).
    auto& amb_in = add<gas::Ambient>("amb_in", b1::p_atm, b1::T_atm, b1::phi_atm, b1::y_O2_atm, p_sat);  // §1.3 inlet
    auto& sm = add<gas::ManifoldVolume>("sm", b1::V_sm, rs::p_sm, rs::m_sm, b1::gamma, b1::R_a, b1::y_O2_atm,
                                        amb_in.vapour_fraction());  // §1.5, ambient air
    auto& ca = add<gas::MoistVolume>("ca", std::array<bool, 3>{true, true, false}, b1::V_ca, T_st,
                                     std::array<double, 4>{rs::m_O2, rs::m_N2, 0.0, rs::m_w_ca}, p_sat);  // §1.7
    auto& ca_in = add<gas::MassFlowSensor>("ca_in");                // cathode inlet flows (lambda_O2)
    auto& hum = add<gas::Humidifier>("hum", b1::phi_des, T_st, p_sat);  // §1.6
    auto& cooler = add<gas::Cooler>("cooler", T_st);                // §1.6
    auto& rm = add<gas::IsothermalVolume>("rm", b1::V_rm, T_st, rs::p_rm, b1::R_a, b1::y_O2_atm, 0.0);  // §1.8, T_rm = T_st
    auto& ca_exh = add<gas::MassFlowSensor>("ca_exh");              // cathode outlet flows (balances)
    auto& amb_out = add<gas::Ambient>("amb_out", b1::p_atm, b1::T_atm, b1::phi_atm, b1::y_O2_atm, p_sat);
    auto& tank = add<gas::HydrogenTank>("tank", b1::p_H2_tank, T_st);  // §1.9, humidified at T_st
    auto& an = add<gas::MoistVolume>("an", std::array<bool, 3>{false, false, true}, b1::V_an, T_st,
                                     std::array<double, 4>{0.0, 0.0, rs::m_H2, rs::m_w_an}, p_sat);  // §1.9
    auto& shaft = add<rotational::Inertia>("shaft", b1::J_cp, rs::omega_cp);                   // §1.4
    auto& comp = add<gas::Compressor>("comp", b1::compressor_constants(choices.eta_cp), b1::compressor_map,
                                      rs::omega_cp);  // §1.3
    auto& psm = add<gas::PressureSensor>("psm");                    // p_sm
    auto& sm_out = add<gas::LinearOrifice>("sm_out", b1::k_sm_out);  // §1.5 W_sm,out
    auto& ca_out = add<gas::LinearOrifice>("ca_out", b1::k_ca_out);  // §1.7 W_ca,out
    auto& rm_out = add<gas::Nozzle>("rm_out", b1::C_D_rm, b1::A_T_rm, b1::gamma, b1::R_nozzle);  // §1.8 W_rm,out
    auto& valve = add<gas::ProportionalValve>("valve", b1::K1, b1::K2, b1::phi_an_in, p_sat);  // §1.9 W_an,in
    auto& an_in = add<gas::MassFlowSensor>("an_in");                // anode inlet flows (balances)
    // Air path: ambient -> compressor -> supply manifold -> orifice -> cooler
    // -> humidifier (tap on the manifold) -> sensor -> cathode -> orifice ->
    // sensor -> return manifold -> nozzle -> ambient.
    connect(comp.a, amb_in.port);
    connect(comp.b, sm.port);
    connect(psm.port, sm.port);
    connect(sm_out.a, sm.port);
    connect(sm_out.b, cooler.a);
    connect(cooler.b, hum.a);
    connect(hum.tap, sm.port);
    connect(hum.b, ca_in.a);
    connect(ca_in.b, ca.port);
    connect(ca_out.a, ca.port);
    connect(ca_out.b, ca_exh.a);
    connect(ca_exh.b, rm.port);
    connect(rm_out.a, rm.port);
    connect(rm_out.b, amb_out.port);
    // Hydrogen path: tank -> valve (p_ref = p_sm) -> sensor -> anode.
    connect(tank.port, valve.a);
    connect(valve.b, an_in.a);
    connect(an_in.b, an.port);
    connect(psm.p, valve.p_ref);
    // Stack (§1.10, §1.11).
    auto& stack = add<Stack>("stack", b1::n_cells, b1::A_fc_cm2, p_sat);
    connect(stack.cathode, ca.port);
    connect(stack.anode, an.port);
    // Compressor drive (§1.4): v_cm -> armature -> torque on the shaft.
    auto& v_cm_in = add<control::Gain>("v_cm_in", 1.0, "V");
    auto& supply = add<electrical::SignalVoltage>("motor_supply");
    auto& i_cm = add<electrical::CurrentSensor>("motor_current");
    auto& motor = add<rotational::DCMotor>("motor", b1::k_t, b1::k_v, b1::R_cm, b1::eta_cm);
    auto& ground = add<electrical::Ground>("motor_ground");
    connect(v_cm_in.y, supply.v);
    connect(supply.p, i_cm.p);
    connect(i_cm.n, motor.p);
    connect(motor.n, supply.n);
    connect(supply.n, ground.p);
    connect(motor.flange, shaft.flange);
    connect(comp.flange, shaft.flange);
    auto& omega_cp = add<rotational::SpeedSensor>("omega_cp");
    connect(omega_cp.flange, shaft.flange);
    // Performance outputs (§1.12): P_cm = v_cm I_cm (erratum 9), P_net = P_st - P_cm.
    auto& P_cm = add<control::Product>("P_cm", "W");
    auto& P_net = add<control::Sum>("P_net", std::vector<double>{1.0, -1.0}, "W");
    auto& lambda = add<OxygenExcessRatio>("lambda_O2");
    connect(v_cm_in.y, P_cm.u1);
    connect(i_cm.i, P_cm.u2);
    connect(stack.P_st, P_net.u(0));
    connect(P_cm.y, P_net.u(1));
    connect(ca_in.W_O2, lambda.W_in);
    connect(stack.W_O2_rct, lambda.W_rct);

    p_ = &stack.p;
    n_ = &stack.n;
    v_cm_ = &v_cm_in.u;
    expose(stack.p, "p");
    expose(stack.n, "n");
    expose(v_cm_in.u, "v_cm");
    expose(comp.W, "W_cp");
    expose(psm.p, "p_sm");
    expose(stack.v_st, "v_st");
    expose(stack.I_st, "I_st");
    expose(lambda.lambda, "lambda_O2");
    expose(stack.P_st, "P_st");
    expose(P_cm.y, "P_cm");
    expose(P_net.y, "P_net");
    expose(omega_cp.w, "omega_cp");
  }
  std::string type_name() const override { return "fuelcell.FuelCellSystem"; }
  const b1::Choices& choices() const { return choices_; }

  electrical::Pin& p() const { return *p_; }
  electrical::Pin& n() const { return *n_; }
  RealInput& v_cm() const { return *v_cm_; }

  // The 8 differential states that reach equilibrium (all but the cathode
  // water ca.m_w, which grows while liquid accumulates, §1.14), relative to
  // this system's path prefix.
  static std::vector<std::string> steady_state_names(const std::string& prefix) {
    std::vector<std::string> out;
    for (const char* s : {"ca.m_O2", "ca.m_N2", "an.m_H2", "an.m_w", "shaft.w", "sm.p", "sm.m", "rm.p"})
      out.push_back(prefix + s);
    return out;
  }

 private:
  b1::Choices choices_;

 public:
  Parameter T_st;  // the parts read it at run time: its one home (they have no T of their own)

 private:
  electrical::Pin* p_ = nullptr;
  electrical::Pin* n_ = nullptr;
  RealInput* v_cm_ = nullptr;
};

}  // namespace fchps::fuelcell
