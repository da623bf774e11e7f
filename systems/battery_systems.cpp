#include "fchps/systems/battery_systems.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "fchps/components/battery/battery_args.hpp"
#include "fchps/components/battery/pack.hpp"
#include "fchps/components/battery/spm.hpp"
#include "fchps/components/control/profiles.hpp"
#include "fchps/components/electrical/basic.hpp"
#include "fchps/components/electrical/sources.hpp"
#include "fchps/framework/install_paths.hpp"
#include "fchps/framework/solver_settings.hpp"
#include "fchps/systems/figures.hpp"
#include "fchps/systems/library.hpp"

namespace fchps {

namespace {

// ConstantCurrent drives I from its p through itself to its n: with its p
// on the battery's p the current leaves the battery at p (discharge).
void load_and_ground(Composite& sys, Port& p, Port& n, double ampere) {
  auto& load = sys.add<electrical::ConstantCurrent>("load", ampere);
  auto& ground = sys.add<electrical::Ground>("ground");
  sys.connect(load.p, p);
  sys.connect(load.n, n);
  sys.connect(n, ground.p);
}

}  // namespace

void check_cell_cut_offs(const Component& model, const GivenValues& given) {
  model.visit([&](const Component& c) {
    const auto* cell = dynamic_cast<const battery::P2DCell*>(&c);
    if (!cell) return;
    // The voltage the cell's own start sets (not on a hot path: allocates).
    std::vector<double> x(cell->variable_count(), 0.0), xp(x.size(), 0.0);
    cell->start(x.data(), xp.data());
    const double v0 = x[cell->v.index];
    auto refuse = [&](const Parameter& cut_off, const char* relation) {
      const std::string key = cut_off.key_path(), origin = given.origin(key);
      std::ostringstream msg;
      if (origin != "default") msg << origin << ": ";
      msg << "'" << key << "' = " << number_text(cut_off()) << " V" << (origin == "default" ? " (its default)" : "")
          << " is not " << relation << " the start voltage of '" << cell->path() << "', " << number_text(v0)
          << " V (the open-circuit voltage at " << cell->soc0.key_path() << " = " << number_text(cell->soc0())
          << "): the run would start past its cut-off, which then never stops it";
      throw SettingError(msg.str());
    };
    if (!(cell->v_min() < v0)) refuse(cell->v_min, "below");
    if (!(cell->v_max() > v0)) refuse(cell->v_max, "above");
  });
}

std::unique_ptr<Component> build_cell_discharge(double c_rate, double soc0, battery::P2DMesh mesh) {
  const battery::CellParams params = battery::smith_cell();
  auto sys = std::make_unique<Composite>("cell_discharge");
  auto& cell = sys->add<battery::P2DCell>("cell", params, mesh, soc0);
  load_and_ground(*sys, cell.p, cell.n, c_rate * params.nominal_capacity_Ah);
  return sys;
}

std::unique_ptr<Component> build_pack_discharge(int n_series, int n_parallel, double c_rate, double soc0,
                                                battery::P2DMesh mesh) {
  const battery::CellParams params = battery::smith_cell();
  auto sys = std::make_unique<Composite>("pack_discharge");
  auto& pack = sys->add<battery::ScaledPack>("pack", n_series, n_parallel, params, mesh, soc0);
  load_and_ground(*sys, pack.p, pack.n, c_rate * n_parallel * params.nominal_capacity_Ah);
  return sys;
}

std::unique_ptr<Component> build_series_string(int K, double c_rate, double soc0, double rel_spread,
                                               battery::P2DMesh mesh, unsigned seed) {
  const battery::CellParams params = battery::smith_cell();
  auto sys = std::make_unique<Composite>("series_string");
  auto& string = sys->add<battery::SeriesString>("string", battery::spread_cells(params, K, rel_spread, seed), mesh, soc0);
  load_and_ground(*sys, string.p(), string.n(), c_rate * params.nominal_capacity_Ah);
  return sys;
}

std::unique_ptr<Component> build_paper_pack_discharge(double c_rate, double soc0, battery::P2DMesh mesh) {
  const battery::PackParams pk = battery::paper_pack();
  auto sys = std::make_unique<Composite>("paper_pack_discharge");
  auto& pack = sys->add<battery::ScaledPack>("pack", pk.n_series, pk.n_parallel, pk.cell, mesh, soc0);
  load_and_ground(*sys, pack.p, pack.n, c_rate * pk.capacity_Ah());
  return sys;
}

std::unique_ptr<Component> build_spm_discharge(double c_rate, double soc0) {
  const battery::CellParams params = battery::smith_cell();
  auto sys = std::make_unique<Composite>("spm_discharge");
  auto& cell = sys->add<battery::SpmCell<4>>("cell", params, soc0);
  load_and_ground(*sys, cell.p, cell.n, c_rate * params.nominal_capacity_Ah);
  return sys;
}

std::unique_ptr<Component> build_cell_profile(const std::string& csv_path, double soc0, battery::P2DMesh mesh) {
  const battery::CellParams params = battery::smith_cell();
  auto sys = std::make_unique<Composite>("cell_profile");
  auto& cell = sys->add<battery::P2DCell>("cell", params, mesh, soc0);
  auto [times, values] = control::read_profile_csv(csv_path);
  auto& profile = sys->add<control::PiecewiseConstant>("profile", std::move(times), std::move(values), "A");
  // SignalCurrent drives its input from its p through itself to its n: with
  // its p on cell.p a positive profile value leaves the cell at p, i.e.
  // discharges it (as ConstantCurrent in build_cell_discharge).
  auto& load = sys->add<electrical::SignalCurrent>("load");
  auto& ground = sys->add<electrical::Ground>("ground");
  sys->connect(profile.y, load.i);
  sys->connect(load.p, cell.p);
  sys->connect(load.n, cell.n);
  sys->connect(cell.n, ground.p);
  return sys;
}

namespace {

// A constant-current discharge runs past the capacity (the cut-off ends the
// run) with 120 outputs per hour of discharge at its C-rate. rtol 1e-5, from
// the time-against-error table (bench/results/summary.md): within 0.06 mV and
// 3e-6 of the capacity of a tight-tolerance run from 1C to 40C, a tenth of
// the default mesh's own error (docs/battery-accuracy.md), at 0.7x the time
// of rtol 1e-6; rtol 1e-4 would add 0.6 mV.
SolverOptions discharge_options(double c_rate, double soc_span) {
  const double rate = std::max(std::abs(c_rate), 1e-3);
  return solver_options(1.25 * 3600.0 * soc_span / rate, 30.0 / rate, 1e-5);
}

const Range kCRate = Range::closed(-1000, 1000);  // C: multiples of the nominal capacity per hour

struct CellDischarge {
  double c_rate = 1.0;
  battery::P2DMesh mesh;
};
struct PackDischarge {
  double c_rate = 1.0, soc0 = 0.8;
};
struct StringDischarge {
  double c_rate = 1.0;
  battery::SeriesStringArgs string = [] {
    battery::SeriesStringArgs a;
    a.spread = 0.03;  // a few per cent between cells of one batch
    return a;
  }();
};
struct SpmDischarge {
  double c_rate = 1.0;
};
struct CellProfile {
  std::string csv;  // empty: the bundled pulse profile
};

std::string bundled_profile() {
  if (const char* env = std::getenv("FCHPS_CELL_PROFILE")) return env;
  return bundled_path("data/pulse_profile.csv", "tests/data/pulse_profile.csv");
}

const std::vector<std::string> kCellRecord = {"cell.v", "cell.i", "cell.soc", "cell.soc_n", "cell.P",
                                              "cell.theta_se_n_m*", "cell.theta_se_p_m*", "cell.c_e_m*",
                                              "cell.n_Li_*"};

SystemBuild discharge(std::unique_ptr<Component> model, SolverOptions options, std::vector<std::string> record,
                      const std::string& current, const std::string& voltage) {
  SystemBuild b;
  b.model = std::move(model);
  b.options = std::move(options);
  b.record = std::move(record);
  b.stop_ends_run = true;  // the cut-off is how a discharge ends
  b.start_checks.push_back(check_cell_cut_offs);
  b.roles = {{"discharge.current", {current}}};
  if (!voltage.empty()) b.roles.push_back({"discharge.voltage", {voltage}});
  add_role_figures(b);
  return b;
}

}  // namespace

void register_battery_systems(SystemRegistry& registry) {
  Fields<CellDischarge> cell;
  cell.real("c_rate", &CellDischarge::c_rate, "C", kCRate, "discharge current in C (1C = 6 A; < 0 charges)")
      .nest("cell.", &CellDischarge::mesh, battery::mesh_fields());
  registry.add("cell-discharge",
               "Smith 6 Ah P2D cell (300 states): constant-current discharge to the cut-off (cell.v_min_V)", cell,
               [](const CellDischarge& c, const GivenValues&) {
                 return discharge(build_cell_discharge(c.c_rate, 1.0, c.mesh), discharge_options(c.c_rate, 1.0),
                                  kCellRecord, "cell.i", "cell.v");
               });

  Fields<PackDischarge> pack;
  pack.real("c_rate", &PackDischarge::c_rate, "C", kCRate, "discharge current in C (1C = 10 A)")
      .real("pack.cell.soc0", &PackDischarge::soc0, "1", Range::closed(0, 1), "start state of charge");
  registry.add("paper-pack-discharge",
               "the paper's 10 Ah pack (28 Smith cells in series, area scaled to 10 Ah) discharged from 80 % SOC", pack,
               [](const PackDischarge& c, const GivenValues&) {
                 return discharge(build_paper_pack_discharge(c.c_rate, c.soc0), discharge_options(c.c_rate, c.soc0),
                                  {"pack.v", "pack.i", "pack.soc", "pack.cell.P", "pack.cell.theta_se_*_m*",
                                   "pack.cell.c_e_m*", "pack.cell.n_Li_*"},
                                  "pack.i", "pack.v");
               });

  Fields<StringDischarge> string;
  string.real("c_rate", &StringDischarge::c_rate, "C", kCRate, "discharge current in C (1C = 6 A)")
      .nest("string.", &StringDischarge::string, battery::series_string_fields());
  registry.add("series-string", "K individually modelled P2D cells in series with a seeded parameter spread", string,
               [](const StringDischarge& c, const GivenValues&) {
                 auto sys = std::make_unique<Composite>("series_string");
                 const auto& a = c.string;
                 auto& s = sys->add<battery::SeriesString>("string", a.cells(), a.mesh, a.soc0);
                 load_and_ground(*sys, s.p(), s.n(),
                                 c.c_rate * battery::cell_preset(a.cell).nominal_capacity_Ah);
                 return discharge(std::move(sys), discharge_options(c.c_rate, a.soc0),
                                  {"string.cell0.v", "string.cell0.soc", "string.cell*.soc", "string.cell0.P"},
                                  "string.cell0.i", "");
               });

  Fields<CellProfile> profile;
  profile.text("profile.csv", &CellProfile::csv,
               "current profile (time_s,current_A; positive discharges); empty: $FCHPS_CELL_PROFILE or the bundled "
               "5C pulse, rest, 5C charge, rest");
  registry.add("cell-profile", "P2D cell under a current profile from CSV", profile,
               [](const CellProfile& c, const GivenValues&) {
                 auto b = discharge(build_cell_profile(c.csv.empty() ? bundled_profile() : c.csv, 0.8),
                                    solver_options(5580.0, 10.0), kCellRecord, "cell.i", "cell.v");
                 b.record.push_back("profile.y");
                 return b;
               });

  Fields<SpmDischarge> spm;
  spm.real("c_rate", &SpmDischarge::c_rate, "C", kCRate, "discharge current in C (1C = 6 A)");
  registry.add("spm-discharge", "single-particle model of the Smith cell (4 cathode shells), constant-current discharge",
               spm, [](const SpmDischarge& c, const GivenValues&) {
                 return discharge(build_spm_discharge(c.c_rate, 1.0), discharge_options(c.c_rate, 1.0),
                                  {"cell.v", "cell.i", "cell.soc"}, "cell.i", "cell.v");
               });
}

}  // namespace fchps
