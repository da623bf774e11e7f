// Model files: a topology from the component library in a text file. The
// paper's FCHPS as a file equals the built-in schematic; a small circuit
// meets its closed form; sub-models nest and are overridden from outside;
// every mistake is refused with its file and line before anything runs.
#include "fchps/app/model_file.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>

#include "support.hpp"

namespace fchps {
namespace {

namespace fs = std::filesystem;

fs::path scratch_dir() {
  const fs::path dir = fs::temp_directory_path() / "fchps_model_file_test";
  fs::create_directories(dir);
  return dir;
}

std::string write(const std::string& name, const std::string& text) {
  const fs::path p = scratch_dir() / name;
  std::ofstream(p) << text;
  return p.string();
}

// The refusal of preparing `path` (with sets), or "" if it was accepted.
std::string refusal(const std::string& path, const KeyValues& sets = {}) {
  try {
    testing::prepare(path, sets);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

TEST(ModelFile, ThePapersFchpsAsAFileEqualsTheBuiltInSchematic) {
  const auto built_in = testing::run_target("sim1");
  const auto file = testing::run_target("paper-fchps");
  EXPECT_EQ(file->prepared.target.kind, Target::Kind::Model);
  EXPECT_EQ(file->assembly->size(), built_in->assembly->size());
  EXPECT_EQ(file->assembly->pattern().nnz(), built_in->assembly->pattern().nnz());
  const auto& names = built_in->recorder->names();
  ASSERT_EQ(file->recorder->names(), names);
  ASSERT_EQ(file->recorder->times().size(), built_in->recorder->times().size());
  double worst = 0;
  std::string where;
  for (const auto& name : names) {
    const auto a = built_in->column(name), b = file->column(name);
    for (std::size_t k = 0; k < a.size(); ++k) {
      const double d = std::abs(a[k] - b[k]) / std::max({std::abs(a[k]), std::abs(b[k]), 1e-300});
      if (d > worst) worst = d, where = name;
    }
  }
  EXPECT_LE(worst, 1e-9) << "in " << where;
  // The same figures from the same roles.
  ASSERT_EQ(file->figures.size(), built_in->figures.size());
  for (std::size_t k = 0; k < file->figures.size(); ++k) {
    EXPECT_EQ(file->figures[k].first, built_in->figures[k].first);
    if (file->figures[k].first == "real_time_factor") continue;
    EXPECT_NEAR(file->figures[k].second, built_in->figures[k].second, 1e-9 * std::abs(built_in->figures[k].second) + 1e-15)
        << file->figures[k].first;
  }
  // The paper's run, not another: its final SOC within the default
  // tolerance's error (measured 7e-6 to 1.3e-5) of a rtol 1e-8 run's 0.656893.
  EXPECT_NEAR(file->figure("soc_final"), 0.656893, 3e-5);
  EXPECT_EQ(file->figure("riccati_solves"), 71.0);
}

TEST(ModelFile, TheRcCircuitMeetsItsClosedFormAndTakesOverrides) {
  auto file = testing::run_target(model_dir() + "/rc-circuit.toml", {{"r.R_Ohm", "2000"}});
  const auto& t = file->recorder->times();
  const auto v = file->column("c.v");
  ASSERT_EQ(t.size(), 101u);
  for (std::size_t k = 0; k < t.size(); ++k) EXPECT_NEAR(v[k], 10.0 * (1.0 - std::exp(-t[k] / 2.0)), 1e-6);
  // By name, as any target: the file is found among the bundled model files.
  EXPECT_EQ(find_target("rc-circuit").kind, Target::Kind::Model);
  EXPECT_EQ(find_target("rc").kind, Target::Kind::System);
  EXPECT_EQ(find_target("paper-fchps").kind, Target::Kind::Model);
}

// Sets an environment variable for a scope and restores what was there.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const std::string& value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = old;
    ::setenv(name, value.c_str(), 1);
  }
  ~ScopedEnv() {
    if (old_) ::setenv(name_, old_->c_str(), 1);
    else ::unsetenv(name_);
  }
  ScopedEnv(const ScopedEnv&) = delete;
  ScopedEnv& operator=(const ScopedEnv&) = delete;

 private:
  const char* name_;
  std::optional<std::string> old_;
};

// A name is looked up in list_targets()'s order without reading every file:
// a scenario file before a model file before a built-in system of that name.
TEST(ModelFile, ANameFindsTheScenarioThenTheModelThenTheSystem) {
  const fs::path scenarios = scratch_dir() / "precedence_scenarios", models = scratch_dir() / "precedence_models";
  fs::create_directories(scenarios);
  fs::create_directories(models);
  std::ofstream(scenarios / "rc.toml") << "[scenario]\nsystem = \"rc\"\ndescription = \"a scenario named rc\"\n";
  std::ofstream(models / "rc.toml") << "[model]\ndescription = \"a model named rc\"\n";
  std::ofstream(models / "rlc.toml") << "[model]\ndescription = \"a model named rlc\"\n";
  std::ofstream(models / "only-model.toml") << "[model]\ndescription = \"a model file\"\n";
  fs::create_directories(scenarios / "rlc.toml");  // a folder is no scenario: the model of that name wins
  const ScopedEnv scenario_env("FCHPS_SCENARIO_DIR", scenarios.string()), model_env("FCHPS_MODEL_DIR", models.string());
  const Target rc = find_target("rc"), rlc = find_target("rlc"), model = find_target("only-model");
  EXPECT_EQ(rc.kind, Target::Kind::Scenario);
  EXPECT_EQ(rc.description, "a scenario named rc");
  EXPECT_EQ(rlc.kind, Target::Kind::Model);  // before the built-in system rlc
  EXPECT_EQ(rlc.description, "a model named rlc");
  EXPECT_EQ(model.kind, Target::Kind::Model);
  EXPECT_EQ(find_target("cell-discharge").kind, Target::Kind::System);
  std::string unknown;
  try {
    find_target("only-modle");
  } catch (const std::exception& e) {
    unknown = e.what();
  }
  EXPECT_NE(unknown.find("did you mean only-model"), std::string::npos) << unknown;
  EXPECT_THROW(find_target(""), UsageError);
}

TEST(ModelFile, SubModelsNestAndTheirParametersAreSetFromOutside) {
  write("divider.toml", R"([model]
description = "two resistors in series, top and bottom pins"
connect = [["r1.n", "r2.p"]]
ports = { top = "r1.p", bottom = "r2.n", middle = "r2.p" }
[r1]
type = "electrical.Resistor"
R_Ohm = 1.0
[r2]
type = "electrical.Resistor"
R_Ohm = 1.0
)");
  const std::string outer = write("uses_divider.toml", R"([model]
connect = [["source.p", "div.top"], ["div.bottom", "source.n"], ["source.n", "ground.p"],
           ["probe.p", "div.middle"], ["probe.n", "ground.p"]]
record = ["probe.v"]
[source]
type = "electrical.ConstantVoltage"
V_V = 12.0
[div]
model = "divider.toml"
r2.R_Ohm = 3.0
[probe]
type = "electrical.VoltageSensor"
[ground]
type = "electrical.Ground"
[run]
t_end_s = 1.0
init = "consistent"
)");
  auto run = testing::run_target(outer);
  for (double v : run->column("probe.v")) EXPECT_NEAR(v, 12.0 * 3.0 / 4.0, 1e-9);
  // The command line overrides the including file, which overrides the sub-model.
  run = testing::run_target(outer, {{"div.r1.R_Ohm", "3"}});
  for (double v : run->column("probe.v")) EXPECT_NEAR(v, 6.0, 1e-9);
  // A file that includes itself is refused, not recursed into forever.
  const std::string loop = write("loop.toml", "[model]\n[me]\nmodel = \"loop.toml\"\n");
  EXPECT_NE(refusal(loop).find("nested deeper than 16"), std::string::npos) << refusal(loop);
}

// A circuit with one mistake at a time; each refusal names the file and line.
const std::string kCircuit = R"([model]
connect = [["source.p", "r.p"], ["r.n", "source.n"], ["source.n", "ground.p"]]
record = ["r.p.i"]
[source]
type = "electrical.ConstantVoltage"
V_V = 1.0
[r]
type = "electrical.Resistor"
R_Ohm = 1.0
[ground]
type = "electrical.Ground"
)";

std::string with(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return text.replace(at, from.size(), to);
}

TEST(ModelFile, EveryMistakeIsNamedWithItsFileAndLine) {
  EXPECT_EQ(refusal(write("ok.toml", kCircuit)), "");
  // An unknown type, with the nearest.
  auto e = refusal(write("type.toml", with(kCircuit, "electrical.Resistor", "electrical.Resistr")));
  EXPECT_NE(e.find("type.toml:8: unknown component type 'electrical.Resistr'; did you mean electrical.Resistor"),
            std::string::npos)
      << e;
  // An unknown parameter, a parameter in the wrong unit, one without its unit.
  e = refusal(write("param.toml", with(kCircuit, "R_Ohm = 1.0", "R_Ohm = 1.0\nRx_Ohm = 2.0")));
  EXPECT_NE(e.find("param.toml:10: unknown key 'r.Rx_Ohm'"), std::string::npos) << e;
  e = refusal(write("unit.toml", with(kCircuit, "R_Ohm = 1.0", "R_kOhm = 1.0")));
  EXPECT_NE(e.find("unit.toml:9: 'r.R_kOhm': the parameter R of 'r' is in Ohm: write r.R_Ohm"), std::string::npos) << e;
  // A required parameter left out.
  e = refusal(write("required.toml", with(kCircuit, "R_Ohm = 1.0\n", "")));
  EXPECT_NE(e.find("required.toml:7: 'r' (electrical.Resistor) needs R_Ohm [Ohm]"), std::string::npos) << e;
  // An unknown component or port in a connection, and ports that cannot connect.
  e = refusal(write("port.toml", with(kCircuit, "[\"r.n\", \"source.n\"]", "[\"rr.n\", \"source.n\"]")));
  EXPECT_NE(e.find("port.toml:2: no component 'rr' for port 'rr.n'; did you mean r?"), std::string::npos) << e;
  e = refusal(write("pin.toml", with(kCircuit, "[\"r.n\", \"source.n\"]", "[\"r.q\", \"source.n\"]")));
  EXPECT_NE(e.find("pin.toml:2:"), std::string::npos) << e;
  EXPECT_NE(e.find("has no port 'q'"), std::string::npos) << e;
  e = refusal(write("kinds.toml", with(kCircuit, "[\"source.n\", \"ground.p\"]]",
                                       "[\"source.n\", \"ground.p\"], [\"r.n\", \"k.y\"]]\n[k]\ntype = \"control.Constant\"\nk = 1.0")));
  EXPECT_NE(e.find("kinds.toml:2: connect in"), std::string::npos) << e;
  EXPECT_NE(e.find("cannot connect 'r.n' (electrical) to 'k.y' (signal)"), std::string::npos) << e;
  // Two outputs on one signal, an input nobody drives.
  e = refusal(write("outputs.toml", kCircuit + "[a]\ntype = \"control.Constant\"\nk = 1.0\n[b]\ntype = \"control.Constant\"\n"
                                               "k = 2.0\n[g]\ntype = \"control.Gain\"\nk = 1.0\n"));
  EXPECT_NE(e.find("outputs.toml:18: signal input 'g.u' of control.Gain is driven by no output"), std::string::npos) << e;
  e = refusal(write("two.toml", with(kCircuit, "[\"source.n\", \"ground.p\"]]", "[\"source.n\", \"ground.p\"], [\"a.y\", \"b.y\"]]") +
                                    "[a]\ntype = \"control.Constant\"\nk = 1.0\n[b]\ntype = \"control.Constant\"\nk = 2.0\n"));
  EXPECT_NE(e.find("signal outputs 'a.y', 'b.y' are connected to each other"), std::string::npos) << e;
  EXPECT_NE(e.find("two.toml:12:"), std::string::npos) << e;
  // A pin connected to nothing, a network without ground.
  e = refusal(write("dangling.toml", with(kCircuit, "[\"r.n\", \"source.n\"], ", "")));
  EXPECT_NE(e.find("dangling.toml:7: electrical port 'r.n' of electrical.Resistor is connected to nothing"),
            std::string::npos)
      << e;
  // A table that is no component, and a mistake on the command line.
  e = refusal(write("table.toml", kCircuit + "[stray]\nx = 1\n"));
  EXPECT_NE(e.find("table.toml:12: table [stray] is no component"), std::string::npos) << e;
  e = refusal(write("ok2.toml", kCircuit), {{"r.R_Ohm", "-1"}});
  EXPECT_NE(e.find("--set r.R_Ohm: parameter 'r.R_Ohm' (electrical.Resistor: resistance) = -1 Ohm is outside (0, inf) "
                   "Ohm: it must be > 0"),
            std::string::npos)
      << e;
}

TEST(ModelFile, AMissingGroundIsNamedBeforeSolving) {
  const std::string path = write(
      "noground.toml", with(with(kCircuit, ", [\"source.n\", \"ground.p\"]", ""), "[ground]\ntype = \"electrical.Ground\"\n", ""));
  const auto p = testing::prepare(path);
  try {
    assemble(p);
    ADD_FAILURE() << "a network without ground was accepted";
  } catch (const ModelError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("noground.toml: "), std::string::npos) << m;
    EXPECT_NE(m.find("has no reference potential (add a Ground connected to it)"), std::string::npos) << m;
  }
}

}  // namespace
}  // namespace fchps
