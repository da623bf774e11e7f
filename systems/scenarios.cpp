#include "systems/scenarios.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>

#include "components/battery/p2d_cell.hpp"
#include "components/battery/p2d_observables.hpp"
#include "components/reference/heat2d.hpp"
#include "components/reference/robertson.hpp"
#include "framework/text.hpp"
#include "systems/battery_pack_systems.hpp"
#include "systems/battery_profile_systems.hpp"
#include "systems/battery_systems.hpp"
#include "systems/fchps_scenarios.hpp"
#include "systems/fuelcell_systems.hpp"

namespace fchps {

Settings Scenario::resolve(const Settings& overrides) const {
  Settings s;
  for (const auto& d : settings) s[d.name] = d.value;
  for (const auto& [key, value] : overrides) {
    if (!s.count(key)) throw ModelError("scenario '" + name + "' has no setting '" + key + "'");
    s[key] = value;
  }
  return s;
}

SolverOptions Scenario::options_for(const Settings& overrides) const {
  SolverOptions o = options;
  if (adjust) adjust(resolve(overrides), o);
  return o;
}

// A builder that takes no settings.
template <class F>
static std::function<std::unique_ptr<Component>(const Settings&)> plain(F f) {
  return [f](const Settings&) { return std::unique_ptr<Component>(f()); };
}

// A constant-current discharge: run past the capacity (the cut-off ends the
// run), 120 outputs per hour of discharge at this C-rate.
static void discharge_window(double c_rate, double soc_span, SolverOptions& o) {
  const double rate = std::max(std::abs(c_rate), 1e-3);
  o.t_end = 1.25 * 3600.0 * soc_span / rate;
  o.output_interval = 30.0 / rate;
}

static SolverOptions options(double t_end, double interval, double rtol, double atol) {
  SolverOptions o;
  o.t_end = t_end;
  o.output_interval = interval;
  o.rtol = rtol;
  o.atol = atol;
  return o;
}

const std::vector<Scenario>& scenarios() {
  static const std::vector<Scenario> list = [] {
    std::vector<Scenario> s;
    s.push_back({"rlc", "1 V step at 1 ms into a series RLC circuit (underdamped); the current main job",
                 plain(build_rlc_step), options(0.02, 1e-4, 1e-8, 1e-10), {"step.y", "c.v", "l.i", "r.p.v"}});
    s.push_back({"rc", "10 V source charging 1 mF through 1 kOhm", plain(build_rc_charge), options(5.0, 0.05, 1e-8, 1e-10),
                 {"c.v", "r.p.i"}});
    s.push_back({"rc_pi", "sampled PI controller (Ts = 50 ms) regulating an RC circuit to 5 V",
                 plain(build_rc_sampled_pi),
                 options(5.0, 0.05, 1e-8, 1e-10), {"pi.u", "c.v", "r.p.i"}});
    s.push_back({"supercap-bus",
                 "constant-power load fed by a supercapacitor through the DC/DC converter, PI on the bus voltage",
                 plain(build_supercap_bus), options(10.0, 0.01, 1e-8, 1e-8),
                 {"bus.v", "supercap.v", "converter.I_conv", "pi.u", "demand.y", "load_energy.y", "esr_loss_energy.y",
                  "damper_loss_energy.y"}});
    {
      // The uncertain items, by name or number (--set p_sat=ccps or p_sat=2).
      namespace b1 = fuelcell::pukrushpan2004;
      auto names = [](const auto& list) { return std::vector<std::string>(list.begin(), list.end()); };
      const std::vector<ScenarioSetting> choices = {
          {"p_sat", 0, "1", "water saturation pressure: " + b1::known_choices<b1::SaturationPressure>(),
           names(b1::ChoiceNames<b1::SaturationPressure>::names)},
          {"eta_cp", 0, "1", "compressor efficiency: " + b1::known_choices<b1::CompressorEfficiency>(),
           names(b1::ChoiceNames<b1::CompressorEfficiency>::names)}};
      auto chosen = [](const Settings& st) {
        return b1::Choices{b1::choice_at<b1::SaturationPressure>(st.at("p_sat")),
                           b1::choice_at<b1::CompressorEfficiency>(st.at("eta_cp"))};
      };
      Scenario fc;
      fc.name = "fc-steady";
      fc.description = "PEM fuel cell system (9 states) at a fixed stack current and motor voltage: the steady point "
                       "(one row; --set t_end=10 --set output_interval=0.25 for a trajectory)";
      fc.settings = {{"I_st", 191.0, "A", "stack current"}, {"v_cm", 164.0, "V", "compressor motor voltage"}};
      fc.settings.insert(fc.settings.end(), choices.begin(), choices.end());
      fc.builder = [chosen](const Settings& st) { return build_fc_steady(st.at("I_st"), st.at("v_cm"), chosen(st)); };
      fc.options = fc_steady_options();
      fc.record = fc_record();
      s.push_back(fc);
      Scenario step;
      step.name = "fc-step";
      step.description = "fuel cell system: stack current 100 -> 150 -> 191 -> 250 A, v_cm by the feed-forward law (eq. 16)";
      step.settings = choices;
      step.builder = [chosen](const Settings& st) { return build_fc_step(chosen(st)); };
      step.options = fc_options(20.0, 0.25);
      step.record = fc_record();
      s.push_back(step);
    }
    {
      SolverOptions o = options(4e10, 0, 1e-4, 1e-6);
      o.init = InitMode::Given;
      o.stop_at_end = false;  // as idaRoberts_klu: step past the last output and interpolate
      for (int k = 0; k < 12; ++k) o.output_times.push_back(0.4 * std::pow(10.0, k));
      s.push_back({"robertson", "Robertson kinetics DAE (SUNDIALS idaRoberts_klu)",
                   plain([] { return std::make_unique<reference::Robertson>("robertson"); }), o,
                   {"*"}});
    }
    {
      SolverOptions o = options(10.24, 0, 0.0, 1e-8);
      o.output_times = {0.01, 0.02, 0.04, 0.08, 0.16, 0.32, 0.64, 1.28, 2.56, 5.12, 10.24};
      s.push_back({"heat2d", "2-D heat equation DAE on a 10x10 grid (SUNDIALS idaHeat2D_klu)",
                   plain([] { return std::make_unique<reference::Heat2D>("heat", 10); }), o,
                   {"*"}});
    }
    {
      Scenario c;
      c.name = "cell-discharge";
      c.description = "Smith 6 Ah P2D cell (300 states): constant-current discharge to the cut-off voltage";
      c.settings = {{"c_rate", 1.0, "1/h", "discharge current in C (1C = 6 A)"},
                    {"soc0", 1.0, "1", "start state of charge (cathode based)"},
                    {"v_cut", 2.8, "V", "cut-off voltage: the run stops there"},
                    {"n_neg", 12, "1", "finite volumes in the negative electrode"},
                    {"n_sep", 12, "1", "finite volumes in the separator"},
                    {"n_pos", 12, "1", "finite volumes in the positive electrode"},
                    {"n_r", 11, "1", "radial nodes per particle"},
                    {"r_spacing", 2, "1", "radial grid (docs/battery-accuracy.md)", {"uniform", "geometric", "matched"}},
                    {"r_stretch", 30, "1", "geometric grid: centre interval / surface interval"},
                    {"r_t_min", 1e-5, "R^2/D", "matched grid: start of the matched window"}};
      c.builder = [](const Settings& s) {
        const double spacing = s.at("r_spacing");
        if (spacing != 0 && spacing != 1 && spacing != 2)
          throw ModelError("--set r_spacing: expected uniform, geometric or matched (0, 1, 2)");
        battery::P2DMesh mesh{static_cast<int>(s.at("n_neg")), static_cast<int>(s.at("n_sep")),
                              static_cast<int>(s.at("n_pos")), static_cast<int>(s.at("n_r")),
                              static_cast<battery::RadialSpacing>(static_cast<int>(s.at("r_spacing"))),
                              s.at("r_stretch"), s.at("r_t_min")};
        auto model = build_cell_discharge(s.at("c_rate"), s.at("soc0"), mesh);
        model->set_parameter("cell.v_min", s.at("v_cut"));
        return model;
      };
      c.options = options(4500.0, 30.0, 1e-6, 1e-8);
      c.adjust = [](const Settings& s, SolverOptions& o) { discharge_window(s.at("c_rate"), 1.0, o); };
      c.record = {"cell.v", "cell.i", "cell.soc", "cell.soc_n"};
      // Power, surface and electrolyte extremes, lithium inventories (post-processed).
      c.columns = [](const Assembly& a) { return battery::p2d_observables(a, "cell"); };
      c.summarize = [](const Recorder& r, const Simulation& sim, const Settings&) {
        const auto i = r.column("cell.i"), v = r.column("cell.v");
        const auto& t = r.times();
        double charge = 0;  // C, trapezoid over the outputs (exact at constant current)
        for (std::size_t k = 1; k < t.size(); ++k) charge += 0.5 * (i[k] + i[k - 1]) * (t[k] - t[k - 1]);
        return std::vector<std::pair<std::string, double>>{
            {"capacity_Ah", charge / 3600.0}, {"v_start_V", v.front()}, {"v_end_V", v.back()},
            {"t_cutoff_s", sim.stop_reason().empty() ? -1.0 : sim.time()}};
      };
      s.push_back(c);
      // The same protocol on packs and on the reduced model.
      Scenario pack = c;
      pack.name = "paper-pack-discharge";
      pack.description = "the paper's 10 Ah pack (28 Smith cells in series, area scaled to 10 Ah) discharged from 80 % SOC";
      pack.settings = {{"c_rate", 1.0, "1/h", "discharge current in C (1C = 10 A)"},
                       {"soc0", 0.8, "1", "start state of charge (cathode based)"}};
      pack.builder = [](const Settings& st) { return build_paper_pack_discharge(st.at("c_rate"), st.at("soc0")); };
      pack.adjust = [](const Settings& st, SolverOptions& o) { discharge_window(st.at("c_rate"), st.at("soc0"), o); };
      pack.record = {"pack.scale.v", "pack.scale.i", "pack.cell.soc"};
      pack.summarize = nullptr;
      pack.columns = [](const Assembly& a) { return battery::p2d_observables(a, "pack.cell"); };
      s.push_back(pack);
      Scenario string = c;
      string.name = "series-string";
      string.description = "K individually modelled P2D cells in series with a seeded parameter spread";
      string.settings = {{"K", 4, "1", "cells in series"},
                         {"c_rate", 1.0, "1/h", "discharge current in C (1C = 6 A)"},
                         {"spread", 0.03, "1", "relative spread of area, D_s_n and R_f between cells"}};
      string.builder = [](const Settings& st) {
        return build_series_string(static_cast<int>(st.at("K")), st.at("c_rate"), 1.0, st.at("spread"));
      };
      string.adjust = c.adjust;
      string.record = {"string.cell0.v", "string.cell0.soc"};
      string.summarize = nullptr;
      string.columns = [](const Assembly& a) { return battery::p2d_observables(a, "string.cell0"); };
      s.push_back(string);
      Scenario profile = c;
      profile.name = "cell-profile";
      profile.description =
          "P2D cell under a current profile from CSV (time_s,current_A; positive discharges): $FCHPS_CELL_PROFILE, "
          "default tests/data/pulse_profile.csv (5C pulse, rest, 5C charge, rest)";
      profile.settings = {{"soc0", 0.8, "1", "start state of charge (cathode based)"},
                          {"v_cut", 2.8, "V", "discharge cut-off voltage"},
                          {"v_max", 4.3, "V", "charge cut-off voltage"}};
      profile.builder = [](const Settings& st) {
        const char* env = std::getenv("FCHPS_CELL_PROFILE");
        const std::string path = env ? env : std::string(FCHPS_SOURCE_DIR) + "/tests/data/pulse_profile.csv";
        auto model = build_cell_profile(path, st.at("soc0"));
        model->set_parameter("cell.v_min", st.at("v_cut"));
        model->set_parameter("cell.v_max", st.at("v_max"));
        return model;
      };
      profile.options = options(5580.0, 10.0, 1e-6, 1e-8);
      profile.adjust = nullptr;
      profile.record = {"cell.v", "cell.i", "cell.soc", "cell.soc_n", "profile.y"};
      s.push_back(profile);
      Scenario spm = c;
      spm.name = "spm-discharge";
      spm.description = "single-particle model of the Smith cell (4 cathode shells), constant-current discharge";
      spm.settings = {{"c_rate", 1.0, "1/h", "discharge current in C (1C = 6 A)"},
                      {"soc0", 1.0, "1", "start state of charge (cathode based)"}};
      spm.builder = [](const Settings& st) { return build_spm_discharge(st.at("c_rate"), st.at("soc0")); };
      spm.record = {"cell.v", "cell.i", "cell.soc"};
      spm.columns = nullptr;
      s.push_back(spm);
    }
    // The FCHPS scenarios are files (systems/scenarios/*.toml), in name order.
    std::vector<std::string> files;
    std::error_code ec;
    for (const auto& entry : std::filesystem::directory_iterator(fchps_scenario_dir(), ec))
      if (entry.path().extension() == ".toml") files.push_back(entry.path().string());
    std::sort(files.begin(), files.end());
    for (const auto& path : files) s.push_back(fchps_file_scenario(path));
    return s;
  }();
  return list;
}

const Scenario& find_scenario(const std::string& name) {
  std::vector<std::string> names;
  for (const auto& s : scenarios()) {
    if (s.name == name) return s;
    names.push_back(s.name);
  }
  std::string msg = "unknown scenario '" + name + "'";
  const auto near = close_matches(name, names);
  msg += near.empty() ? " (known: " + join_names(names) + ")" : "; did you mean " + join_names(near) + "?";
  throw ModelError(msg);
}

}  // namespace fchps
