// Discharge curves of the P2D cell for the accuracy study
// (docs/battery-accuracy.md): one constant-current discharge of
// build_cell_discharge (the `cell-discharge` scenario's model) from 100 %
// SOC to 2.8 V, on any mesh and radial grid, at chosen tolerances, written
// as CSV (t, V) at given output times, with the time of the cut-off in a
// comment line. scripts/p2d_reference.sh runs it on refined meshes to make
// the converged reference curves kept in tests/data/.
//
//   fchps_p2d_curves --rate 40 --mesh 48,24,48,41 --spacing geometric
//                    --stretch 20 [--t-min 1e-5] --rtol 1e-9 --atol 1e-11
//                    [--times FILE | --grid N] [--out FILE]
//
// --grid N (default 200) writes 1 s, then N - 1 equal steps to 95 % of the
// discharge (found by a first run to the cut-off); --times FILE reads the
// output times from the first column of a CSV (e.g. a reference's).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "fchps/framework/recorder.hpp"
#include "fchps/framework/solver.hpp"
#include "fchps/systems/battery_systems.hpp"

using namespace fchps;

namespace {

[[noreturn]] void usage(const std::string& why) {
  std::cerr << "fchps_p2d_curves: " << why
            << "\nusage: fchps_p2d_curves --rate C [--mesh n_neg,n_sep,n_pos,n_r] [--spacing uniform|geometric|matched]"
               " [--stretch S] [--t-min T] [--v-accuracy V] [--rtol R] [--atol A] [--times FILE | --grid N] [--out FILE]\n";
  std::exit(2);
}

double number(const std::string& flag, const std::string& text) {
  std::size_t used = 0;
  double v = 0;
  try {
    v = std::stod(text, &used);
  } catch (...) {
    used = 0;
  }
  if (used == 0 || used != text.size()) usage(flag + ": '" + text + "' is not a number");
  return v;
}

struct Curve {
  std::vector<double> t, v;
  double t_cut = NAN;
  long steps = 0;
  double wall_s = 0;
};

double v_accuracy = -1;  // --v-accuracy: the cell's output check threshold (< 0: the cell's default)

Curve discharge(double rate, const battery::P2DMesh& mesh, double rtol, double atol,
                const std::vector<double>& times) {
  auto model = build_cell_discharge(rate, 1.0, mesh);
  if (v_accuracy >= 0) model->set_parameter("cell.v_accuracy", v_accuracy);
  Assembly a(*model);
  SolverOptions o;
  o.t_end = 1.2 * 3600.0 * 1.1 / rate + 10.0;  // beyond any cut-off
  o.rtol = rtol;
  o.atol = atol;
  o.output_times = times;
  if (times.empty()) o.output_interval = o.t_end;
  Recorder rec(a, {"cell.v"});
  Simulation sim(a, o);
  sim.add_observer(&rec);
  sim.run();
  if (sim.stop_reason().find("v_min") == std::string::npos)
    throw std::runtime_error("the discharge did not end at the cut-off: '" + sim.stop_reason() + "'");
  Curve c;
  c.t_cut = sim.time();
  c.steps = sim.stats().steps;
  c.wall_s = sim.stats().wall_time_s;
  for (const SimulationWarning& w : sim.warnings()) std::cerr << "warning: " << w.message << "\n";
  const auto v = rec.column("cell.v");
  for (std::size_t k = 0; k < v.size(); ++k) {
    if (!times.empty() && rec.times()[k] < times.front()) continue;  // the start's row
    if (rec.times()[k] >= c.t_cut) break;  // the stop's own row
    c.t.push_back(rec.times()[k]);
    c.v.push_back(v[k]);
  }
  return c;
}

}  // namespace

int main(int argc, char** argv) {
  double rate = NAN, stretch = 1.0, rtol = 1e-6, atol = 1e-8;
  battery::P2DMesh mesh;
  std::string times_file, out;
  int grid = 200;
  for (int k = 1; k < argc; ++k) {
    const std::string flag = argv[k];
    if (k + 1 >= argc) usage(flag + " needs a value");
    const std::string value = argv[++k];
    if (flag == "--rate") rate = number(flag, value);
    else if (flag == "--stretch") stretch = number(flag, value);
    else if (flag == "--t-min") mesh.r_t_min = number(flag, value);
    else if (flag == "--v-accuracy") v_accuracy = number(flag, value);
    else if (flag == "--rtol") rtol = number(flag, value);
    else if (flag == "--atol") atol = number(flag, value);
    else if (flag == "--grid") grid = static_cast<int>(number(flag, value));
    else if (flag == "--times") times_file = value;
    else if (flag == "--out") out = value;
    else if (flag == "--spacing") {
      if (value == "uniform") mesh.r_spacing = battery::RadialSpacing::Uniform;
      else if (value == "geometric") mesh.r_spacing = battery::RadialSpacing::Geometric;
      else if (value == "matched") mesh.r_spacing = battery::RadialSpacing::Matched;
      else usage("--spacing: expected uniform, geometric or matched, got '" + value + "'");
    } else if (flag == "--mesh") {
      int n[4];
      std::istringstream s(value);
      char comma;
      if (!(s >> n[0] >> comma >> n[1] >> comma >> n[2] >> comma >> n[3]))
        usage("--mesh: expected n_neg,n_sep,n_pos,n_r, got '" + value + "'");
      mesh.n_neg = n[0], mesh.n_sep = n[1], mesh.n_pos = n[2], mesh.n_r = n[3];
    } else {
      usage("unknown flag '" + flag + "'");
    }
  }
  if (!(rate > 0)) usage("--rate C (> 0) is required");
  mesh.r_stretch = stretch;
  try {
    std::vector<double> times;
    if (!times_file.empty()) {
      std::ifstream in(times_file);
      if (!in) usage("--times: cannot read '" + times_file + "'");
      std::string line;
      while (std::getline(in, line)) {
        if (line.empty() || line[0] == '#' || line[0] == 't') continue;
        times.push_back(std::stod(line.substr(0, line.find(','))));
      }
    } else {
      const double t_cut = discharge(rate, mesh, rtol, atol, {}).t_cut;
      const double t_last = 0.95 * t_cut;
      for (int k = 0; k < grid; ++k) times.push_back(1.0 + (t_last - 1.0) * k / (grid - 1));
    }
    const Curve c = discharge(rate, mesh, rtol, atol, times);
    std::ofstream file;
    if (!out.empty()) file.open(out);
    std::ostream& os = out.empty() ? std::cout : file;
    os << std::setprecision(12);
    os << "# rate_C=" << rate << " mesh=" << mesh.n_neg << "," << mesh.n_sep << "," << mesh.n_pos << "," << mesh.n_r
       << " spacing=" << battery::spacing_name(mesh.r_spacing) << " stretch=" << stretch << " t_min=" << mesh.r_t_min << " rtol=" << rtol << " atol=" << atol << " steps=" << c.steps << "\n";
    os << "# t_cut_s=" << c.t_cut << "\n";
    os << "t_s,v_V\n";
    for (std::size_t k = 0; k < c.t.size(); ++k) os << c.t[k] << "," << c.v[k] << "\n";
    std::cerr << "rate " << rate << "C: cut-off at " << std::setprecision(10) << c.t_cut << " s, " << c.steps
              << " steps, " << c.wall_s << " s\n";
  } catch (const std::exception& e) {
    std::cerr << "fchps_p2d_curves: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
