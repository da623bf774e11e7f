#include "systems/fchps_scenarios.hpp"

#include <algorithm>
#include <cstdlib>
#include <filesystem>

namespace fchps {

namespace {

// Every key the files know, with the member it sets: one table, so the
// reader, the defaults and `fchps list` cannot disagree.
struct Key {
  const char* name;
  double FchpsRun::*run = nullptr;
  double FchpsConfig::*config = nullptr;
  double SupercapConfig::*supercap = nullptr;
};

const std::vector<Key>& scalar_keys() {
  static const std::vector<Key> keys = {
      {"run.t_end_s", &FchpsRun::t_end_s},
      {"run.output_interval_s", &FchpsRun::output_interval_s},
      {"run.rtol", &FchpsRun::rtol},
      {"run.atol", &FchpsRun::atol},
      {"metric.cost_from_s", &FchpsRun::cost_from_s},
      {"battery.soc0", nullptr, &FchpsConfig::soc0},
      {"converter.inductance_H", nullptr, &FchpsConfig::inductance_H},
      {"power_ctrl.soc_ref", nullptr, &FchpsConfig::soc_ref},
      {"power_ctrl.q_I_conv_per_A2", nullptr, &FchpsConfig::q_I_conv},
      {"power_ctrl.q_soc", nullptr, &FchpsConfig::q_soc},
      {"power_ctrl.r_D", nullptr, &FchpsConfig::r_D},
      {"power_ctrl.resolve_threshold", nullptr, &FchpsConfig::resolve_threshold},
      {"power_ctrl.D_min", nullptr, &FchpsConfig::D_min},
      {"power_ctrl.D_max", nullptr, &FchpsConfig::D_max},
      {"ekf.sample_time_s", nullptr, &FchpsConfig::ekf_sample_time_s},
      {"ekf.soc0", nullptr, &FchpsConfig::ekf_soc0},
      {"ekf.sigma_soc0", nullptr, &FchpsConfig::ekf_sigma_soc0},
      {"ekf.sigma_v_V", nullptr, &FchpsConfig::ekf_sigma_v_V},
      {"ekf.q_theta_per_s", nullptr, &FchpsConfig::ekf_q_theta},
      {"ekf.nominal_shadow", nullptr, &FchpsConfig::nominal_shadow_filter},
      {"ekf.sensitivity", nullptr, &FchpsConfig::soc_sensitivity},
      {"ekf.model", nullptr, &FchpsConfig::ekf_model},
      {"noise.current_A", nullptr, &FchpsConfig::noise_current_A},
      {"noise.voltage_V", nullptr, &FchpsConfig::noise_voltage_V},
      {"noise.flow_kg_s", nullptr, &FchpsConfig::noise_flow_kg_s},
      {"noise.sample_time_s", nullptr, &FchpsConfig::noise_sample_time_s},
      {"noise.seed", nullptr, &FchpsConfig::noise_seed},
      {"model_error.relative", nullptr, &FchpsConfig::model_error},
      {"model_error.c_smax_p", nullptr, &FchpsConfig::error_c_smax_p},
      {"model_error.c_smax_n", nullptr, &FchpsConfig::error_c_smax_n},
      {"model_error.D_s_n", nullptr, &FchpsConfig::error_D_s_n},
      {"model_error.D_s_p", nullptr, &FchpsConfig::error_D_s_p},
      {"model_error.a_s_p", nullptr, &FchpsConfig::error_a_s_p},
      {"model_error.a_s_n", nullptr, &FchpsConfig::error_a_s_n},
      {"model_error.area", nullptr, &FchpsConfig::error_area},
      {"supercap.capacitance_F", nullptr, nullptr, &SupercapConfig::capacitance_F},
      {"supercap.esr_Ohm", nullptr, nullptr, &SupercapConfig::esr_Ohm},
      {"supercap.v_ref_V", nullptr, nullptr, &SupercapConfig::v_ref_V},
      {"supercap.kp_v_A_per_V", nullptr, nullptr, &SupercapConfig::kp_v_A_per_V},
      {"supercap.ki_v_A_per_Vs", nullptr, nullptr, &SupercapConfig::ki_v_A_per_Vs},
      {"supercap.I_max_A", nullptr, nullptr, &SupercapConfig::I_max_A},
      {"supercap.kp_i_per_A", nullptr, nullptr, &SupercapConfig::kp_i_per_A},
      {"supercap.ki_i_per_As", nullptr, nullptr, &SupercapConfig::ki_i_per_As},
  };
  return keys;
}

struct FileRun {
  FchpsRun run;
  SupercapConfig supercap;
};

double& member(FileRun& r, const Key& k) {
  return k.run ? r.run.*k.run : k.config ? r.run.config.*k.config : r.supercap.*k.supercap;
}
double member(const FileRun& r, const Key& k) {
  return k.run ? r.run.*k.run : k.config ? r.run.config.*k.config : r.supercap.*k.supercap;
}

FileRun read(const ScenarioFile& f) {
  FileRun out;
  FchpsRun& r = out.run;
  r.system = f.text("scenario.system", r.system);
  r.description = f.text("scenario.description", "");
  if (r.system != "fchps" && r.system != "fc-supercap")
    throw ScenarioFileError(f.source() + ":" + std::to_string(f.line("scenario.system")) + ": unknown system '" +
                            r.system + "' (known: fchps, fc-supercap)");
  for (const Key& k : scalar_keys()) {
    if (k.run) r.*k.run = f.number(k.name, r.*k.run);
    if (k.config) r.config.*k.config = f.number(k.name, r.config.*k.config);
    if (k.supercap) out.supercap.*k.supercap = f.number(k.name, out.supercap.*k.supercap);
  }
  r.config.load_time_s = f.numbers("load.time_s");
  r.config.load_power_W = f.numbers("load.power_W");
  f.reject_unused();
  return out;
}

// Physical sense of the values, after any command-line override; errors name the key and its line.
void validate(const FileRun& out, const ScenarioFile& f) {
  const FchpsRun& r = out.run;
  auto fail = [&](const char* key, const std::string& why) {
    const int line = f.line(key);
    throw ScenarioFileError(f.source() + (line > 0 ? ":" + std::to_string(line) : std::string()) + ": '" + key + "' " +
                            why);
  };
  const auto& t = r.config.load_time_s;
  if (t.size() != r.config.load_power_W.size()) fail("load.power_W", "needs one power per entry of load.time_s");
  if (t.empty()) fail("load.time_s", "needs at least one entry");
  for (std::size_t k = 1; k < t.size(); ++k)
    if (!(t[k] > t[k - 1])) fail("load.time_s", "must increase strictly");
  for (double p : r.config.load_power_W)
    if (!(p > 0)) fail("load.power_W", "must be positive (a power request)");
  if (!(r.t_end_s > t.front())) fail("run.t_end_s", "must lie after the first load time");
  if (!(r.output_interval_s > 0)) fail("run.output_interval_s", "must be positive");
  if (!(r.config.soc0 > 0 && r.config.soc0 < 1)) fail("battery.soc0", "must lie in (0, 1)");
  if (!(r.config.ekf_soc0 > 0 && r.config.ekf_soc0 < 1)) fail("ekf.soc0", "must lie in (0, 1)");
  if (!(r.config.ekf_sample_time_s > 0)) fail("ekf.sample_time_s", "must be positive");
  if (!(r.config.inductance_H > 0)) fail("converter.inductance_H", "must be positive");
  if (!(r.config.r_D > 0)) fail("power_ctrl.r_D", "must be positive (R of the LQ cost)");
  if (!(r.config.q_I_conv >= 0 && r.config.q_soc >= 0)) fail("power_ctrl.q_soc", "weights must not be negative");
  if (!(r.config.D_min >= 0 && r.config.D_min < r.config.D_max && r.config.D_max <= 1))
    fail("power_ctrl.D_max", "needs 0 <= D_min < D_max <= 1");
  if (r.config.nominal_shadow_filter != 0.0 && r.config.nominal_shadow_filter != 1.0)
    fail("ekf.nominal_shadow", "must be 0 (off) or 1 (a nominal filter beside the loop's, Table 2)");
  if (r.config.soc_sensitivity != 0.0 && r.config.soc_sensitivity != 1.0)
    fail("ekf.sensitivity", "must be 0 (off) or 1 (d soc_hat / d ln p of the six Table 2 parameters)");
  if (r.config.ekf_model != 0.0 && r.config.ekf_model != 1.0)
    fail("ekf.model", "must be 0 (SPM with anode lag) or 1 (SPMe)");
  if (!(out.supercap.capacitance_F > 0)) fail("supercap.capacitance_F", "must be positive");
  for (const Key& k : scalar_keys())
    if (std::string(k.name).rfind("model_error.", 0) == 0 && !(member(out, k) > -1.0))
      fail(k.name, "must be above -1 (a relative error)");
}


// The file with command-line overrides of its scalar keys, validated.
FileRun load_with(const std::string& path, const Settings& settings) {
  const ScenarioFile f = ScenarioFile::load(path);
  FileRun r = read(f);
  for (const auto& [key, value] : settings) {
    const auto k = std::find_if(scalar_keys().begin(), scalar_keys().end(), [&](const Key& x) { return key == x.name; });
    if (k == scalar_keys().end()) throw ScenarioFileError(f.source() + ": no scalar key '" + key + "' to set");
    member(r, *k) = value;
  }
  validate(r, f);
  return r;
}

}  // namespace

FchpsRun read_fchps_run(const ScenarioFile& file) {
  const FileRun r = read(file);
  validate(r, file);
  return r.run;
}

std::string fchps_scenario_dir() {
  if (const char* dir = std::getenv("FCHPS_SCENARIO_DIR")) return dir;
  return std::string(FCHPS_SOURCE_DIR) + "/systems/scenarios";
}

Scenario fchps_file_scenario(const std::string& path) {
  Scenario s;
  s.name = std::filesystem::path(path).stem().string();
  // The settings are the file's scalar keys; a broken file still lists,
  // and fails with its message when used.
  try {
    const ScenarioFile f = ScenarioFile::load(path);
    const FileRun defaults = read(f);
    validate(defaults, f);
    s.description = defaults.run.description + " [" + path + "]";
    s.record = defaults.run.system == "fc-supercap" ? fc_supercap_record() : fchps_record();
    FileRun effective = defaults;
    for (const Key& k : scalar_keys())
      s.settings.push_back({k.name, member(effective, k), "", f.has(k.name) ? "set in the file" : "default"});
  } catch (const std::exception& e) {
    s.description = std::string("(invalid) ") + e.what();
  }
  s.builder = [path](const Settings& st) -> std::unique_ptr<Component> {
    const FileRun r = load_with(path, st);
    if (r.run.system == "fc-supercap") return build_fc_supercap(r.run.config, r.supercap);
    return build_fchps(r.run.config);
  };
  s.adjust = [path](const Settings& st, SolverOptions& o) {
    const FileRun r = load_with(path, st);
    o = fchps_options(r.run.config, r.run.t_end_s, r.run.output_interval_s, r.run.system);
    o.rtol = r.run.rtol;
    o.atol = r.run.atol;
  };
  s.columns = [path](const Assembly& a) {
    return a.find("battery.scale.v") >= 0 ? fchps_columns(a) : fc_supercap_columns(a);
  };
  s.summarize = [path](const Recorder& rec, const Simulation& sim, const Settings& st) {
    const FileRun r = load_with(path, st);
    if (r.run.system == "fc-supercap") return fc_supercap_summary(rec, sim, r.run.config);
    return fchps_summary(rec, sim, r.run.config, r.run.cost_from_s);
  };
  return s;
}

}  // namespace fchps
