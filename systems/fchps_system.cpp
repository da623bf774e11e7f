#include "systems/fchps_system.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "components/battery/p2d_observables.hpp"
#include "components/battery/pack.hpp"
#include "components/battery/soc_observer.hpp"
#include "components/battery/soc_sensitivity.hpp"
#include "components/battery/spme.hpp"
#include "components/control/continuous.hpp"
#include "components/control/lqr_block.hpp"
#include "components/control/math.hpp"
#include "components/control/profiles.hpp"
#include "components/control/sampled.hpp"
#include "components/control/sources.hpp"
#include "components/electrical/basic.hpp"
#include "components/electrical/dcdc_converter.hpp"
#include "components/electrical/power_load.hpp"
#include "components/electrical/sensors.hpp"
#include "components/fuelcell/air_flow_controller.hpp"
#include "components/fuelcell/fuel_cell_system.hpp"
#include "components/hybrid/power_split.hpp"
#include "systems/fuelcell_systems.hpp"

namespace fchps {

namespace {

using Ekf = battery::SocObserver<11>;
using Spm = battery::SingleParticleModel<11>;
using FilterModel = battery::SpmWithAnodeLag<11>;
// The SPMe filter (ekf.model = 1): the same particle and lag plus the
// electrolyte on 3/2/3 cells (spme.hpp).
using SpmeFilterModel = battery::SpmeModel<11, 3, 2, 3>;
using SpmeEkf = battery::SocObserver<11, SpmeFilterModel>;
using PowerCtrl = control::LQRBlock<hybrid::PowerSplitModel>;

// The filter's and the controller's view of the cell: the plant's cell with
// the model error of Fig. 6 on the parameters the paper names.
Spm filter_model(const battery::PackParams& pack, const FchpsConfig& c) {
  Spm m = Spm::from(pack.cell, c.soc0);
  const double k = 1.0 + c.model_error;
  m.c_smax_p *= k * (1.0 + c.error_c_smax_p);
  m.c_smax_n *= k * (1.0 + c.error_c_smax_n);
  m.D_s_n *= k * (1.0 + c.error_D_s_n);
  m.D_s_p *= k * (1.0 + c.error_D_s_p);
  m.a_s_n *= k * (1.0 + c.error_a_s_n);
  m.a_s_p *= k * (1.0 + c.error_a_s_p);
  m.A *= 1.0 + c.error_area;
  return m;
}

// A measured signal, through a sampled Gaussian noise block when sigma > 0.
Port& measured(Composite& sys, Port& signal, const std::string& name, double sigma, const FchpsConfig& c,
                     uint64_t stream) {
  if (sigma <= 0) return signal;
  auto& noise = sys.add<control::GaussianNoise>(name, sigma, c.noise_sample_time_s,
                                                static_cast<uint64_t>(c.noise_seed) * 1000 + stream, /*interpolate=*/true);
  sys.connect(signal, noise.u);
  return noise.y;
}

// The air-flow controller of §2.1 on a fuel cell system: I_st, W_cp -> v_cm.
void add_air_flow_control(Composite& sys, fuelcell::FuelCellSystem& fc, const FchpsConfig& c) {
  auto& air_ctrl = sys.add<fuelcell::AirFlowController>("air_ctrl");
  sys.connect(fc.port("I_st"), air_ctrl.I_st);
  sys.connect(measured(sys, fc.port("W_cp"), "W_cp_noise", c.noise_flow_kg_s, c, 1), air_ctrl.W_cp);
  sys.connect(air_ctrl.v_cm, fc.v_cm());
}

// The EKF's design (§1.2): sampling, initial estimate and covariances.
template <class Observer>
struct FilterDesign {
  control::EkfOptions options;
  typename Observer::Filter::Vx x0;
  typename Observer::Filter::Mx P0, Qc;
  typename Observer::Filter::My Rd;
};
template <class Observer = Ekf>
FilterDesign<Observer> filter_design(const typename Observer::Model& model, const FchpsConfig& c) {
  using F = typename Observer::Filter;
  FilterDesign<Observer> f{{c.ekf_sample_time_s, 10, control::EkfNoiseDiscretization::VanLoan}, {}, {}, {}, {}};
  f.x0 = typename F::Vx(model.uniform_state(c.ekf_soc0).data());
  const Spm& spm = battery::cathode_model(model);
  const double theta_sd = c.ekf_sigma_soc0 * (spm.theta0_p - spm.theta100_p);
  // A SOC error moves all cathode nodes together: a fully correlated prior, plus a little
  // independent spread; the anode lag state (and the SPMe's electrolyte) starts known (at rest).
  f.P0 = F::Mx::Identity() * 1e-8;
  f.P0.template topLeftCorner<11, 11>().array() += theta_sd * theta_sd;
  f.Qc = F::Mx::Identity() * c.ekf_q_theta;
  f.Rd = F::My::Constant(c.ekf_sigma_v_V * c.ekf_sigma_v_V);
  return f;
}

// The EKF of §1.2 on the filter model built on `spm` (the SPM with anode
// lag, or with ekf.model = 1 the SPMe), fed the pack current and voltage.
// Returns the estimate's port (`<name>.soc`).
template <class Observer>
Port& add_observer(Composite& sys, const std::string& name, const typename Observer::Model& model,
                   const battery::PackParams& pack, const FchpsConfig& c, Port& current, Port& voltage) {
  const FilterDesign<Observer> f = filter_design<Observer>(model, c);
  auto& ekf = sys.add<Observer>(name, model, f.options, f.x0, f.P0, f.Qc, f.Rd, pack.n_series, pack.n_parallel,
                                Observer::Filter::OutputHold::Ramp);
  sys.connect(current, *ekf.i);
  sys.connect(voltage, *ekf.v);
  return *ekf.soc;
}
// The SPMe on the SPM `spm` (which carries the model error); the electrolyte is the plant's.
SpmeFilterModel spme_filter(const Spm& spm, const battery::PackParams& pack, const FchpsConfig& c) {
  SpmeFilterModel model = SpmeFilterModel::from(pack.cell, c.soc0);
  model.lag.spm = spm;
  return model;
}
Port& add_soc_observer(Composite& sys, const std::string& name, const Spm& spm, const battery::PackParams& pack,
                       const FchpsConfig& c, Port& current, Port& voltage) {
  if (c.ekf_model == 1.0) return add_observer<SpmeEkf>(sys, name, spme_filter(spm, pack, c), pack, c, current, voltage);
  return add_observer<Ekf>(sys, name, FilterModel{spm}, pack, c, current, voltage);
}
// Table 2 to first order (ekf.sensitivity = 1): the nominal filter on Dual<6>
// beside the loop's, `ekf_sensitivity` with ports i, v, soc, dsoc_dln_<p>.
template <class Observer>
Composite& add_sensitivity(Composite& sys, const typename Observer::Model& model, const battery::PackParams& pack,
                           const FchpsConfig& c) {
  const FilterDesign<Observer> f = filter_design<Observer>(model, c);
  return sys.add<battery::SocSensitivity<11, typename Observer::Model>>(
      "ekf_sensitivity", model, f.options, f.x0, f.P0, f.Qc, f.Rd, pack.n_series, pack.n_parallel);
}

// A quadrature y = int u^2 dt of a signal, named `name` (its output is name.y).
void add_square_integral(Composite& sys, const std::string& name, Port& signal) {
  auto square = [](auto x) { return x * x; };
  auto& sq = sys.add<control::StaticFunction<decltype(square)>>(name + "_sq", square);
  auto& integral = sys.add<control::Integrator>(name);
  sys.connect(signal, sq.u);
  sys.connect(sq.y, integral.u);
}

// Every model-error knob of the filter's model (Fig. 6 and Table 2).
constexpr double FchpsConfig::*kModelErrors[] = {
    &FchpsConfig::model_error, &FchpsConfig::error_c_smax_p, &FchpsConfig::error_c_smax_n,
    &FchpsConfig::error_D_s_n, &FchpsConfig::error_D_s_p,    &FchpsConfig::error_a_s_p,
    &FchpsConfig::error_a_s_n, &FchpsConfig::error_area};

bool has_model_error(const FchpsConfig& c) {
  for (auto e : kModelErrors)
    if (c.*e != 0.0) return true;
  return false;
}

// The filter model without any model error (the robustness study's reference).
FchpsConfig without_model_error(FchpsConfig c) {
  for (auto e : kModelErrors) c.*e = 0.0;
  return c;
}

// J = int (lambda_O2 - 2)^2 dt, the figure of merit of the Q/R tuning, as a state.
void add_lambda_cost(Composite& sys, fuelcell::FuelCellSystem& fc) {
  auto square_error = [](auto lambda) { return (lambda - 2.0) * (lambda - 2.0); };
  auto& lambda_error = sys.add<control::StaticFunction<decltype(square_error)>>("lambda_error", square_error);
  auto& lambda_cost = sys.add<control::Integrator>("lambda_cost");
  sys.connect(fc.port("lambda_O2"), lambda_error.u);
  sys.connect(lambda_error.y, lambda_cost.u);
}

}  // namespace

std::unique_ptr<Component> build_fchps(const FchpsConfig& c) {
  if (c.load_time_s.empty() || c.load_time_s.size() != c.load_power_W.size())
    throw ModelError("fchps: the load profile needs as many times as powers (and at least one)");
  if (!(c.soc0 > 0 && c.soc0 < 1)) throw ModelError("fchps: battery soc0 must lie in (0, 1)");
  const battery::PackParams pack = battery::paper_pack();
  auto sys = std::make_unique<Composite>("fchps");

  // ---- plant (Fig. 1)
  auto& fc = sys->add<fuelcell::FuelCellSystem>("fc");
  // Start guesses near the steady state: the converter carries the first load.
  auto& converter =
      sys->add<electrical::DCDCConverter>("converter", c.inductance_H, c.load_power_W.front() / pack.ocv(c.soc0));
  auto& battery = sys->add<battery::ScaledPack>("battery", pack.n_series, pack.n_parallel, pack.cell, c.mesh, c.soc0);
  auto& load = sys->add<electrical::PowerLoad>("load", 1.0, pack.ocv(c.soc0));
  auto& demand = sys->add<control::PiecewiseConstant>("demand", c.load_time_s, c.load_power_W);
  auto& ground = sys->add<electrical::Ground>("ground");
  auto& conv_current = sys->add<electrical::CurrentSensor>("conv_current");  // I_conv into the bus
  auto& batt_current = sys->add<electrical::CurrentSensor>("battery_current");  // discharge current
  auto& bus_voltage = sys->add<electrical::VoltageSensor>("bus_voltage");       // v_batt

  sys->connect(fc.p(), converter.in_p);
  sys->connect(fc.n(), converter.in_n);
  sys->connect(converter.out_p, conv_current.p);
  sys->connect(battery.p, batt_current.p);
  sys->connect(conv_current.n, batt_current.n);  // the bus node
  sys->connect(load.p, batt_current.n);
  sys->connect(bus_voltage.p, batt_current.n);
  for (Port* negative : std::initializer_list<Port*>{&fc.n(), &converter.out_n, &battery.n, &load.n, &bus_voltage.n})
    sys->connect(*negative, ground.p);
  sys->connect(demand.y, load.P);

  add_air_flow_control(*sys, fc, c);

  // ---- SOC estimation (§1.2)
  const Spm spm = filter_model(pack, c);
  Port& i_measured = measured(*sys, batt_current.i, "current_noise", c.noise_current_A, c, 2);
  Port& v_measured = measured(*sys, bus_voltage.v, "voltage_noise", c.noise_voltage_V, c, 3);
  Port& ekf_soc = add_soc_observer(*sys, "ekf", spm, pack, c, i_measured, v_measured);
  if (c.nominal_shadow_filter != 0.0) {
    // The robustness study (Table 2): a nominal filter on the same measurements
    // beside the one in the loop, and eq. (27), int (soc_nom - soc_par)^2 dt, as a state.
    Port& shadow_soc = add_soc_observer(*sys, "ekf_nominal", filter_model(pack, without_model_error(c)), pack, c,
                                        i_measured, v_measured);
    auto& soc_error = sys->add<control::Sum>("soc_error", std::vector<double>{1.0, -1.0});
    sys->connect(shadow_soc, soc_error.u(0));
    sys->connect(ekf_soc, soc_error.u(1));
    add_square_integral(*sys, "soc_error_cost", soc_error.y);
  }
  if (c.soc_sensitivity != 0.0) {
    // Table 2 to first order: the nominal filter on Dual<6> beside the loop's,
    // d soc_hat / d ln p_k for its six parameters, and int (d soc_hat / d ln p_k)^2 dt.
    const Spm nominal_spm = filter_model(pack, without_model_error(c));
    Composite& sens = c.ekf_model == 1.0 ? add_sensitivity<SpmeEkf>(*sys, spme_filter(nominal_spm, pack, c), pack, c)
                                         : add_sensitivity<Ekf>(*sys, FilterModel{nominal_spm}, pack, c);
    sys->connect(i_measured, sens.port("i"));
    sys->connect(v_measured, sens.port("v"));
    for (int k = 0; k < battery::kTable2Count; ++k)
      add_square_integral(*sys, std::string("soc_sensitivity_cost_") + battery::kTable2Names[k],
                          sens.port(std::string("dsoc_dln_") + battery::kTable2Names[k]));
    // Table 2's last row perturbs c_smax,p and c_smax,n together: the cross term too.
    auto& cross = sys->add<control::Product>("soc_sensitivity_cross");
    auto& cross_cost = sys->add<control::Integrator>("soc_sensitivity_cost_c_smax_p_c_smax_n");
    sys->connect(sens.port(std::string("dsoc_dln_") + battery::kTable2Names[0]), cross.u1);
    sys->connect(sens.port(std::string("dsoc_dln_") + battery::kTable2Names[1]), cross.u2);
    sys->connect(cross.y, cross_cost.u);
  }

  // ---- LQ power split (§2.2)
  hybrid::PowerSplitModel split{battery::pack_ocv_table(pack)};
  split.L_H = c.inductance_H;
  split.Q_max_C = spm.capacity_Ah() * 3600.0 * pack.n_parallel;
  split.soc_ref = c.soc_ref;
  Eigen::MatrixXd Q = Eigen::Vector2d(c.q_I_conv, c.q_soc).asDiagonal();
  Eigen::MatrixXd R = Eigen::MatrixXd::Constant(1, 1, c.r_D);
  // First design at the first load and a typical stack voltage; checked again at t0.
  const std::vector<double> s_design{c.load_power_W.front(), 250.0};
  auto& power_ctrl = sys->add<PowerCtrl>("power_ctrl", split, Q, R, 0.0, std::vector<double>{c.D_min},
                                         std::vector<double>{c.D_max}, c.resolve_threshold, s_design);
  sys->connect(measured(*sys, conv_current.i, "I_conv_noise", c.noise_current_A, c, 4), power_ctrl.x(0));
  sys->connect(ekf_soc, power_ctrl.x(1));
  sys->connect(demand.y, power_ctrl.s(0));
  sys->connect(fc.port("v_st"), power_ctrl.s(1));
  sys->connect(power_ctrl.u(0), converter.D);

  add_lambda_cost(*sys, fc);
  return sys;
}

std::unique_ptr<Component> build_fc_supercap(const FchpsConfig& c, const SupercapConfig& u) {
  if (c.load_time_s.empty() || c.load_time_s.size() != c.load_power_W.size())
    throw ModelError("fc-supercap: the load profile needs as many times as powers (and at least one)");
  auto sys = std::make_unique<Composite>("fc_supercap");
  auto& fc = sys->add<fuelcell::FuelCellSystem>("fc");
  auto& converter =
      sys->add<electrical::DCDCConverter>("converter", c.inductance_H, c.load_power_W.front() / u.v_ref_V);
  auto& bank = sys->add<electrical::Capacitor>("supercap", u.capacitance_F, u.v_ref_V);
  auto& esr = sys->add<electrical::Resistor>("esr", u.esr_Ohm);
  auto& load = sys->add<electrical::PowerLoad>("load", 1.0, u.v_ref_V);
  auto& demand = sys->add<control::PiecewiseConstant>("demand", c.load_time_s, c.load_power_W);
  auto& ground = sys->add<electrical::Ground>("ground");
  auto& conv_current = sys->add<electrical::CurrentSensor>("conv_current");
  auto& bank_current = sys->add<electrical::CurrentSensor>("supercap_current");  // discharge current
  auto& bus_voltage = sys->add<electrical::VoltageSensor>("bus_voltage");
  sys->connect(fc.p(), converter.in_p);
  sys->connect(fc.n(), converter.in_n);
  sys->connect(converter.out_p, conv_current.p);
  sys->connect(bank.p, esr.p);
  sys->connect(esr.n, bank_current.p);
  sys->connect(conv_current.n, bank_current.n);  // the bus node
  sys->connect(load.p, bank_current.n);
  sys->connect(bus_voltage.p, bank_current.n);
  for (Port* negative : std::initializer_list<Port*>{&fc.n(), &converter.out_n, &bank.n, &load.n, &bus_voltage.n})
    sys->connect(*negative, ground.p);
  sys->connect(demand.y, load.P);
  add_air_flow_control(*sys, fc, c);
  // Power split by cascade: the bank voltage PI asks for a converter current
  // (the fuel cell follows the mean load, the bank buffers the steps), the
  // current PI sets the duty cycle.
  auto& setpoint = sys->add<control::Constant>("v_ref", u.v_ref_V);
  // Integral parts start near the steady state (the bank idle, the stack carrying the first load).
  const double I_load0 = c.load_power_W.front() / u.v_ref_V;
  auto& voltage_ctrl =
      sys->add<control::PI>("voltage_ctrl", u.kp_v_A_per_V, u.ki_v_A_per_Vs, 0.0, u.I_max_A, 0.0, I_load0);
  auto& current_ctrl =
      sys->add<control::PI>("current_ctrl", u.kp_i_per_A, u.ki_i_per_As, c.D_min, c.D_max, 0.0, u.v_ref_V / 250.0);
  sys->connect(setpoint.y, voltage_ctrl.reference);
  sys->connect(bus_voltage.v, voltage_ctrl.measurement);
  sys->connect(voltage_ctrl.u, current_ctrl.reference);
  sys->connect(conv_current.i, current_ctrl.measurement);
  sys->connect(current_ctrl.u, converter.D);
  add_lambda_cost(*sys, fc);
  return sys;
}

std::vector<std::string> fchps_steady_states(const std::string& system) {
  auto names = fuelcell::FuelCellSystem::steady_state_names("fc.");
  names.push_back("converter.I_conv");
  names.push_back("air_ctrl.I");
  if (system == "fc-supercap") {
    names.push_back("voltage_ctrl.I");
    names.push_back("current_ctrl.I");
  }
  return names;
}

SolverOptions fchps_options(const FchpsConfig& c, double t_end_s, double output_interval_s, const std::string& system) {
  SolverOptions o;
  o.t_end = t_end_s;
  o.output_interval = output_interval_s;
  o.rtol = 1e-6;
  o.atol = 1e-8;
  o.init = InitMode::SteadyState;
  o.steady_states = fchps_steady_states(system);
  // The fuel cell alone at the first load's current, I_st = P_load / v_st, by fixed point on v_st.
  double v_st = 250.0;  // V, a first guess
  for (int pass = 0; pass < 3; ++pass) {
    o.start_values = fc_steady_values(c.load_power_W.front() / v_st);
    for (const auto& [name, value] : o.start_values)
      if (name == "fc.v_st") v_st = value;
  }
  return o;
}

std::vector<std::string> fchps_record() {
  return {"fc.P_st",   "fc.lambda_O2",       "fc.I_st",  "fc.W_cp",   "air_ctrl.W_cp_ref", "fc.v_st",
          "fc.v_cm",   "fc.P_cm",            "ekf.soc",  "converter.I_conv", "converter.D", "lambda_cost.y",
          "fc.p_sm"};
}

std::vector<Recorder::Derived> fchps_columns(const Assembly& a) {
  auto index = [&a](const std::string& name) {
    const int k = a.find(name);
    if (k < 0) throw ModelError("fchps: no variable '" + name + "' to post-process");
    return k;
  };
  const int v = index("battery.scale.v"), i = index("battery.scale.i"), soc = index("battery.cell.soc");
  const int P = index("load.P"), v_out = index("converter.out_p.v"), I_conv = index("converter.I_conv");
  // Every cathode solid node of the pack's cell, as a local SOC.
  std::vector<int> cs;
  for (int k = 0;; ++k) {
    const int j = a.find("battery.cell.c_s_p[" + std::to_string(k) + "]");
    if (j < 0) break;
    cs.push_back(j);
  }
  const auto cell = battery::paper_pack().cell;
  const double c_max = cell.pos.c_s_max, th0 = cell.pos.theta_0, th100 = cell.pos.theta_100;
  auto local_soc = [=](double c) { return (th0 - c / c_max) / (th0 - th100); };
  std::vector<Recorder::Derived> columns{
      {"load.P", "W", [P](const double* y) { return y[P]; }},
      {"battery.v", "V", [v](const double* y) { return y[v]; }},
      {"battery.i", "A", [i](const double* y) { return y[i]; }},
      {"battery.P", "W", [v, i](const double* y) { return y[v] * y[i]; }},
      {"converter.P_out", "W", [v_out, I_conv](const double* y) { return y[v_out] * y[I_conv]; }},
      {"battery.soc", "1", [soc](const double* y) { return y[soc]; }},
      {"battery.soc_solid_min", "1",
       [cs, local_soc](const double* y) {
         double c = -std::numeric_limits<double>::infinity();  // fullest node = lowest SOC
         for (int j : cs) c = std::max(c, y[j]);
         return local_soc(c);
       }},
      {"battery.soc_solid_max", "1",
       [cs, local_soc](const double* y) {
         double c = std::numeric_limits<double>::infinity();
         for (int j : cs) c = std::min(c, y[j]);
         return local_soc(c);
       }},
  };
  for (auto& d : battery::p2d_observables(a, "battery.cell")) columns.push_back(std::move(d));
  // The robustness study's shadow filter and eq. (27), when present.
  std::vector<std::string> optional = {"ekf_nominal.soc", "soc_error_cost.y", "ekf_sensitivity.soc"};
  // The first-order study's sensitivities and their quadratures, when present.
  for (const char* p : battery::kTable2Names) {
    optional.push_back(std::string("ekf_sensitivity.dsoc_dln_") + p);
    optional.push_back(std::string("soc_sensitivity_cost_") + p + ".y");
  }
  optional.push_back("soc_sensitivity_cost_c_smax_p_c_smax_n.y");
  for (const std::string& name : optional)
    if (const int k = a.find(name); k >= 0) columns.push_back({name, "1", [k](const double* y) { return y[k]; }});
  return columns;
}

std::vector<std::string> fc_supercap_record() {
  return {"fc.P_st", "fc.lambda_O2", "fc.I_st", "fc.W_cp", "air_ctrl.W_cp_ref", "fc.v_st", "fc.v_cm",
          "converter.I_conv", "converter.D", "supercap.v", "bus_voltage.v", "voltage_ctrl.u", "lambda_cost.y"};
}

std::vector<Recorder::Derived> fc_supercap_columns(const Assembly& a) {
  const int P = a.find("load.P"), v = a.find("bus_voltage.v"), i = a.find("supercap_current.i");
  const int v_out = a.find("converter.out_p.v"), I_conv = a.find("converter.I_conv");
  if (std::min({P, v, i, v_out, I_conv}) < 0) throw ModelError("fc-supercap: a post-processed variable is missing");
  return {
      {"load.P", "W", [P](const double* y) { return y[P]; }},
      {"supercap.P", "W", [v, i](const double* y) { return y[v] * y[i]; }},
      {"converter.P_out", "W", [v_out, I_conv](const double* y) { return y[v_out] * y[I_conv]; }},
  };
}

namespace {

// The figures both topologies share: real-time factor, bus power balance,
// lambda_O2 extremes and plateau ends, hydrogen, the lambda cost.
void common_summary(const Recorder& r, const Simulation& sim, const FchpsConfig& c, const std::string& storage,
                    double cost_from_s, std::vector<std::pair<std::string, double>>& out) {
  const auto& t = r.times();
  const auto lambda = r.column("fc.lambda_O2"), I_st = r.column("fc.I_st");
  const auto P_load = r.column("load.P"), P_store = r.column(storage + ".P"), P_out = r.column("converter.P_out");
  const auto cost = r.column("lambda_cost.y");
  const SolverStats st = sim.stats();
  out.push_back({"real_time_factor", st.wall_time_s > 0 ? (sim.time() - sim.options().t0) / st.wall_time_s : 0.0});
  double bus_error = 0, charge_st = 0;
  for (std::size_t k = 0; k < t.size(); ++k)
    bus_error = std::max(bus_error, std::abs(P_out[k] + P_store[k] - P_load[k]) / std::max(1.0, std::abs(P_load[k])));
  for (std::size_t k = 1; k < t.size(); ++k) charge_st += 0.5 * (t[k] - t[k - 1]) * (I_st[k] + I_st[k - 1]);
  out.push_back({"bus_power_balance_max_rel_error", bus_error});
  out.push_back({"lambda_O2_min", *std::min_element(lambda.begin(), lambda.end())});
  out.push_back({"lambda_O2_max", *std::max_element(lambda.begin(), lambda.end())});
  // lambda at the end of each plateau: the last output before the next step (or the end).
  for (std::size_t p = 0; p < c.load_time_s.size(); ++p) {
    const double t_next = p + 1 < c.load_time_s.size() ? c.load_time_s[p + 1] : sim.time() + 1.0;
    double value = std::nan("");
    for (std::size_t k = 0; k < t.size(); ++k)
      if (t[k] < t_next - 1e-9 && t[k] >= c.load_time_s[p]) value = lambda[k];
    out.push_back({"lambda_O2_plateau_end_" + std::to_string(p), value});
  }
  // H2 consumed by the reaction: n M_H2 / (2F) int I_st dt.
  out.push_back({"hydrogen_consumed_kg",
                 fuelcell::pukrushpan2004::n_cells * gas::kMolarMass[gas::H2] / (2.0 * gas::F_faraday) * charge_st});
  // int (lambda - 2)^2 dt from cost_from_s (the integrator runs from t0).
  double cost_t0 = 0;
  for (std::size_t k = 0; k < t.size(); ++k)
    if (t[k] <= cost_from_s + 1e-9) cost_t0 = cost[k];
  out.push_back({"lambda_cost", cost.back() - cost_t0});
}

}  // namespace

std::vector<std::pair<std::string, double>> fc_supercap_summary(const Recorder& r, const Simulation& sim,
                                                                const FchpsConfig& c) {
  std::vector<std::pair<std::string, double>> out;
  common_summary(r, sim, c, "supercap", 0.0, out);
  out.push_back({"supercap_v_final_V", r.column("supercap.v").back()});
  return out;
}

namespace {

double discrete_of(const Simulation& sim, const std::string& path, Discrete (*which)(const AtomicComponent&)) {
  const Assembly& a = sim.assembly();
  for (const auto& L : a.leaves())
    if (L.component->path() == path) return a.discrete()[L.discrete0 + which(*L.component).index];
  return std::nan("");
}

}  // namespace

std::vector<std::pair<std::string, double>> fchps_summary(const Recorder& r, const Simulation& sim,
                                                          const FchpsConfig& c, double cost_from_s) {
  std::vector<std::pair<std::string, double>> out;
  common_summary(r, sim, c, "battery", cost_from_s, out);
  const auto& t = r.times();
  const auto P_st = r.column("fc.P_st"), P_load = r.column("load.P"), P_batt = r.column("battery.P");
  const auto soc = r.column("battery.soc"), soc_hat = r.column("ekf.soc"), I_conv = r.column("converter.I_conv");
  // Energy: int P_st + int P_batt = int P_load + the inductor's energy change (lossless converter).
  double E_st = 0, E_batt = 0, E_load = 0;
  for (std::size_t k = 1; k < t.size(); ++k) {
    const double dt = t[k] - t[k - 1];
    E_st += 0.5 * dt * (P_st[k] + P_st[k - 1]);
    E_batt += 0.5 * dt * (P_batt[k] + P_batt[k - 1]);
    E_load += 0.5 * dt * (P_load[k] + P_load[k - 1]);
  }
  const double E_L = 0.5 * c.inductance_H * (I_conv.back() * I_conv.back() - I_conv.front() * I_conv.front());
  out.push_back({"energy_load_J", E_load});
  out.push_back({"energy_stack_J", E_st});
  out.push_back({"energy_battery_J", E_batt});
  out.push_back({"energy_balance_rel_error", std::abs(E_st + E_batt - E_load - E_L) / std::max(1.0, E_load)});
  out.push_back({"soc_start", soc.front()});
  out.push_back({"soc_final", soc.back()});
  out.push_back({"ekf_soc_final", soc_hat.back()});
  double soc_error = 0;  // after the first 10 % of the run (the filter's convergence)
  for (std::size_t k = 0; k < t.size(); ++k)
    if (t[k] >= t.front() + 0.1 * (t.back() - t.front())) soc_error = std::max(soc_error, std::abs(soc[k] - soc_hat[k]));
  out.push_back({"ekf_soc_error_max", soc_error});
  if (std::find(r.names().begin(), r.names().end(), "soc_error_cost.y") != r.names().end()) {
    // Eq. (27): int (soc_nominal - soc_loop)^2 dt over the run, and as a mean
    // square in SOC percentage points (Table 2's "% on SOC mean square error").
    const double integral = r.column("soc_error_cost.y").back();
    const double duration = t.back() - t.front();
    out.push_back({"soc_estimate_mse_integral_s", integral});
    out.push_back({"soc_estimate_mse_pct2", duration > 0 ? 1e4 * integral / duration : std::nan("")});
    const auto nominal = r.column("ekf_nominal.soc");
    double max_difference = 0;
    for (std::size_t k = 0; k < t.size(); ++k) max_difference = std::max(max_difference, std::abs(nominal[k] - soc_hat[k]));
    out.push_back({"soc_estimate_max_difference", max_difference});
  }
  if (std::find(r.names().begin(), r.names().end(), "ekf_sensitivity.soc") != r.names().end()) {
    // Table 2 to first order: p (1 + delta) moves the estimate by eps d soc_hat / d ln p,
    // eps = ln(1 + delta), so e% ~ eps^2 (1/T) int (100 d soc_hat / d ln p)^2 dt.
    const double duration = t.back() - t.front();
    for (const char* p : battery::kTable2Names) {
      const double integral = r.column(std::string("soc_sensitivity_cost_") + p + ".y").back();
      out.push_back({std::string("soc_sensitivity_msq_") + p, duration > 0 ? 1e4 * integral / duration : std::nan("")});
    }
    const double cross = r.column("soc_sensitivity_cost_c_smax_p_c_smax_n.y").back();
    out.push_back({"soc_sensitivity_cross_c_smax_p_c_smax_n", duration > 0 ? 1e4 * cross / duration : std::nan("")});
    // The dual filter's own estimate against a nominal filter's (the shadow, or the loop's
    // when it has no model error): the same samples, the same recursion.
    const bool shadow = std::find(r.names().begin(), r.names().end(), "ekf_nominal.soc") != r.names().end();
    if (shadow || !has_model_error(c)) {
      const auto nominal = r.column(shadow ? "ekf_nominal.soc" : "ekf.soc"), dual = r.column("ekf_sensitivity.soc");
      double worst = 0;
      for (std::size_t k = 0; k < t.size(); ++k) worst = std::max(worst, std::abs(nominal[k] - dual[k]));
      out.push_back({"soc_sensitivity_value_difference", worst});
    }
  }
  out.push_back({"riccati_solves", discrete_of(sim, "power_ctrl", [](const AtomicComponent& a) {
                   return dynamic_cast<const PowerCtrl&>(a).solves();
                 })});
  out.push_back({"riccati_failures", discrete_of(sim, "power_ctrl", [](const AtomicComponent& a) {
                   return dynamic_cast<const PowerCtrl&>(a).failed_solves();
                 })});
  out.push_back({"ekf_updates", discrete_of(sim, "ekf.filter", [](const AtomicComponent& a) {
                   if (const auto* spme = dynamic_cast<const SpmeEkf::Filter*>(&a)) return spme->updates();
                   return dynamic_cast<const Ekf::Filter&>(a).updates();
                 })});
  return out;
}

}  // namespace fchps
