// Accuracy of the default P2D cell (12/12/12 cells, 11 radial nodes on the
// matched grid, the cell-discharge scenario's tolerances) against the
// converged reference curves of tests/data/p2d_reference_<rate>C.csv
// (48/48/48 x 161 geometric, rtol 1e-9; scripts/p2d_reference.sh makes
// them and checks that refining each part moves V by < 0.1 mV), and the
// observed order of convergence in the radial mesh at 10C and 40C. The
// table is docs/battery-accuracy.md.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "components/battery/cell_support.hpp"
#include "support.hpp"
#include "fchps/systems/battery_systems.hpp"

namespace fchps {
namespace {

using battery::P2DMesh;
using battery::RadialSpacing;
using namespace battery_testing;

struct Curve {
  std::vector<double> t, v;
  double t_cut = NAN;
};

Curve reference(int rate) {
  const auto path = std::filesystem::path(__FILE__).parent_path().parent_path().parent_path() / "data" /
                    ("p2d_reference_" + std::to_string(rate) + "C.csv");
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read the reference curve " + path.string());
  Curve c;
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("# t_cut_s=", 0) == 0) c.t_cut = std::stod(line.substr(10));
    if (line.empty() || line[0] == '#' || line[0] == 't') continue;
    const auto comma = line.find(',');
    c.t.push_back(std::stod(line.substr(0, comma)));
    c.v.push_back(std::stod(line.substr(comma + 1)));
  }
  if (c.t.size() < 100 || !std::isfinite(c.t_cut)) throw std::runtime_error("malformed reference " + path.string());
  return c;
}

// A discharge at the cell-discharge scenario's tolerances, V at the given times.
Curve discharge(double rate, const P2DMesh& mesh, const std::vector<double>& times) {
  SolverOptions o = testing::prepare("cell-discharge").build.options;
  o.t_end = 1.2 * 3600.0 / rate;
  o.output_interval = 0;
  o.output_times = times;
  auto run = testing::simulate(build_cell_discharge(rate, 1.0, mesh), o, {"cell.v"});
  EXPECT_NE(run.simulation->stop_reason().find("v_min"), std::string::npos) << run.simulation->stop_reason();
  Curve c;
  c.t_cut = run.simulation->time();
  const auto v = run.column("cell.v");
  for (std::size_t k = 0; k < v.size(); ++k)
    if (run.times()[k] >= times.front() && run.times()[k] < c.t_cut) c.t.push_back(run.times()[k]), c.v.push_back(v[k]);
  return c;
}

struct Error {
  double rms_mV = 0, max_mV = 0, t_cut_percent = 0;
};
Error compare(const Curve& ref, const Curve& c) {
  EXPECT_EQ(c.t.size(), ref.t.size());
  Error e;
  double sum = 0;
  const std::size_t n = std::min(c.t.size(), ref.t.size());
  for (std::size_t k = 0; k < n; ++k) {
    EXPECT_NEAR(c.t[k], ref.t[k], 1e-9);
    const double d = 1e3 * std::abs(c.v[k] - ref.v[k]);
    sum += d * d;
    e.max_mV = std::max(e.max_mV, d);
  }
  e.rms_mV = std::sqrt(sum / n);
  e.t_cut_percent = 100.0 * (c.t_cut - ref.t_cut) / ref.t_cut;
  return e;
}

// The default cell within 2 mV RMS and 5 mV max of the converged solution
// from 1 s to 95 % of the discharge, and its time to 2.8 V within 0.5 %, at
// 1C, 5C, 10C and 40C. The original uniform 11-node grid on the same x mesh
// is run beside it: at 40C it must fail the same bounds (it is ~100 mV and
// 29 % off), which shows the check can.
TEST(P2DAccuracy, DefaultCellIsWithinTwoMillivoltsRmsOfTheConvergedReference) {
  P2DMesh uniform;
  uniform.r_spacing = RadialSpacing::Uniform;
  std::cout << "rate | default: RMS / max [mV], t_cut [%] | uniform 11-node grid: RMS / max [mV], t_cut [%]\n";
  for (int rate : {1, 5, 10, 40}) {
    SCOPED_TRACE(std::to_string(rate) + "C");
    const Curve ref = reference(rate);
    const Error d = compare(ref, discharge(rate, P2DMesh{}, ref.t));
    const Error u = compare(ref, discharge(rate, uniform, ref.t));
    std::cout << std::fixed << std::setprecision(3) << std::setw(3) << rate << "C | " << d.rms_mV << " / " << d.max_mV
              << ", " << std::showpos << d.t_cut_percent << std::noshowpos << " | " << u.rms_mV << " / " << u.max_mV
              << ", " << std::showpos << u.t_cut_percent << std::noshowpos << "\n"
              << std::defaultfloat;
    EXPECT_LT(d.rms_mV, 2.0);
    EXPECT_LT(d.max_mV, 5.0);
    EXPECT_LT(std::abs(d.t_cut_percent), 0.5);
    if (rate == 40) {
      EXPECT_GT(u.max_mV, 5.0);
      EXPECT_GT(std::abs(u.t_cut_percent), 0.5);
    }
  }
}

// Observed order of convergence in the radial mesh, x mesh fixed at the
// default 12/12/12: the geometric grid (centre interval 30x the surface one,
// one smooth map refined) at n_r = 11, 21, 41, on the time to 2.8 V and on
// V at half the discharge; p = log2(|Q_11 - Q_21| / |Q_21 - Q_41|).
// The tolerances are the reference's (rtol 1e-9), so that the time error
// stays below the finest difference.
TEST(P2DAccuracy, RadialMeshConvergesAtSecondOrderAtTenAndFortyC) {
  for (int rate : {10, 40}) {
    const double t_half = 0.5 * reference(rate).t_cut;
    double t_cut[3], v_half[3];
    const int n_r[3] = {11, 21, 41};
    for (int k = 0; k < 3; ++k) {
      P2DMesh m;
      m.n_r = n_r[k];
      m.r_spacing = RadialSpacing::Geometric;
      m.r_stretch = 30.0;
      SolverOptions o = options(1.2 * 3600.0 / rate, 0.0, 1e-9, 1e-11);
      o.output_times = {t_half};
      auto run = testing::simulate(build_cell_discharge(rate, 1.0, m), o, {"cell.v"});
      t_cut[k] = run.simulation->time();
      v_half[k] = NAN;
      for (std::size_t i = 0; i < run.times().size(); ++i)
        if (std::abs(run.times()[i] - t_half) < 1e-9) v_half[k] = run.column("cell.v")[i];
    }
    const double p_t = std::log2(std::abs(t_cut[0] - t_cut[1]) / std::abs(t_cut[1] - t_cut[2]));
    const double p_v = std::log2(std::abs(v_half[0] - v_half[1]) / std::abs(v_half[1] - v_half[2]));
    std::cout << std::setprecision(8) << rate << "C, geometric radial grid n_r = 11 / 21 / 41: t_cut " << t_cut[0]
              << " / " << t_cut[1] << " / " << t_cut[2] << " s (order " << p_t << "), V(" << t_half << " s) "
              << v_half[0] << " / " << v_half[1] << " / " << v_half[2] << " V (order " << p_v << ")\n";
    EXPECT_NEAR(p_t, 2.0, 0.4) << rate << "C";
    EXPECT_NEAR(p_v, 2.0, 0.4) << rate << "C";
  }
}

// The radial grid's output check (P2DCell::check_output, v_accuracy = 5 mV):
// silent on the default cell at 1C-40C with the cell-discharge scenario's
// outputs; once, with the cell's path and key, on grids too coarse for the
// rate: the old uniform 11-node grid at 5C and 40C (16 and 98 mV off the
// reference; it estimates 14 and 96 mV) and the matched grid on 5 nodes at
// 10C (42 mV off). The uniform grid at 1C (3 mV off) stays below 5 mV, and
// v_accuracy = 0 switches the check off.
std::vector<SimulationWarning> warnings_of(double rate, const P2DMesh& mesh, double v_accuracy = 5e-3) {
  auto model = build_cell_discharge(rate, 1.0, mesh);
  model->set_parameter("cell.v_accuracy", v_accuracy);
  const auto run = testing::simulate(std::move(model), testing::prepare("cell-discharge", {{"c_rate", number_text(rate)}}).build.options,
                                     {"cell.v"});
  EXPECT_NE(run.simulation->stop_reason().find("v_min"), std::string::npos) << run.simulation->stop_reason();
  return run.simulation->warnings();
}

TEST(P2DAccuracy, RadialGridWarningFiresOnTooCoarseGridsAndStaysSilentOnTheDefault) {
  for (double rate : {1.0, 5.0, 10.0, 40.0}) EXPECT_TRUE(warnings_of(rate, P2DMesh{}).empty()) << rate << "C";
  P2DMesh uniform;
  uniform.r_spacing = RadialSpacing::Uniform;
  for (double rate : {5.0, 40.0}) {
    const auto w = warnings_of(rate, uniform);
    ASSERT_EQ(w.size(), 1u) << rate << "C";
    EXPECT_EQ(w[0].component, "cell");
    EXPECT_EQ(w[0].key, "radial_grid");
    EXPECT_NE(w[0].message.find("radial grid (11 nodes, uniform) does not resolve"), std::string::npos)
        << w[0].message;
    std::cout << rate << "C, uniform grid: " << w[0].message << "\n";
  }
  EXPECT_TRUE(warnings_of(1.0, uniform).empty());
  EXPECT_TRUE(warnings_of(40.0, uniform, 0.0).empty());
  P2DMesh five;
  five.n_r = 5;
  EXPECT_EQ(warnings_of(10.0, five).size(), 1u);
}

}  // namespace
}  // namespace fchps
