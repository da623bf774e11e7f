// Scenario files: TOML values by dotted key, and every input mistake reported
// with the file, line and key.
#include "fchps/app/input_file.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>

namespace fchps {
namespace {

// The message of the InputFileError `f` throws ("" and a failure if none).
std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputFileError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InputFileError thrown";
  return "";
}

const char* const kSim1 = R"(# sim1: paper section 3
[run]
t_end_s = 500.0
output_interval_s = 0.5
[load]
time_s = [0, 50, 100]
power_W = [20e3, 25e3, 30e3]
[battery]
soc0_1 = 0.5
[ekf]
sample_time_s = 1.0
[noise]
seed = 42
)";

TEST(InputFile, ReadsValuesAndArraysExactly) {
  const auto f = InputFile::parse(kSim1, "sim1.toml");
  EXPECT_EQ(f.source(), "sim1.toml");
  EXPECT_EQ(f.number("run.t_end_s"), 500.0);
  EXPECT_EQ(f.number("run.output_interval_s"), 0.5);
  EXPECT_EQ(f.numbers("load.time_s"), (std::vector<double>{0.0, 50.0, 100.0}));
  EXPECT_EQ(f.numbers("load.power_W"), (std::vector<double>{20e3, 25e3, 30e3}));
  EXPECT_EQ(f.number("battery.soc0_1"), 0.5);
  EXPECT_EQ(f.number("ekf.sample_time_s", 2.0), 1.0);  // present: the fallback is ignored
  EXPECT_EQ(f.number("noise.seed"), 42.0);
  EXPECT_NO_THROW(f.reject_unused());
}

TEST(InputFile, IntegersStringsFlagsAndFallbacks) {
  const auto f = InputFile::parse(
      "[a]\nn = 7\nneg = -3\nx = 0.1\nname = \"rlc\"\non = true\n", "a.toml");
  EXPECT_EQ(f.number("a.n"), 7.0);
  EXPECT_EQ(f.number("a.neg", 0.0), -3.0);
  EXPECT_EQ(f.number("a.x"), 0.1);
  EXPECT_EQ(f.text("a.name", "x"), "rlc");
  EXPECT_TRUE(f.flag("a.on", false));
  EXPECT_EQ(f.number("a.absent_s", 12.5), 12.5);
  EXPECT_EQ(f.text("a.absent", "fallback"), "fallback");
  EXPECT_FALSE(f.flag("a.absent_flag", false));
  EXPECT_NO_THROW(f.reject_unused());
}

TEST(InputFile, NestedTablesAndDottedKeys) {
  const auto f = InputFile::parse(
      "[fc.stack]\ncells = 400\n[gas]\nanode.p_Pa = 1.5e5\ncathode = { p_Pa = 1.2e5 }\n", "n.toml");
  EXPECT_EQ(f.number("fc.stack.cells"), 400.0);
  EXPECT_EQ(f.number("gas.anode.p_Pa"), 1.5e5);
  EXPECT_EQ(f.number("gas.cathode.p_Pa"), 1.2e5);
  EXPECT_TRUE(f.has("fc"));
  EXPECT_TRUE(f.has("fc.stack.cells"));
  EXPECT_FALSE(f.has("fc.stack.cell"));
  EXPECT_FALSE(f.has("g"));  // a prefix of a name is not a table
  EXPECT_EQ(f.line("gas.cathode.p_Pa"), 5);
  EXPECT_EQ(f.line("gas.absent"), 0);
}

TEST(InputFile, MissingKeyNamesTheKey) {
  const auto f = InputFile::parse("[run]\n", "m.toml");
  EXPECT_EQ(error_of([&] { f.number("run.t_end_s"); }), "m.toml: missing key 'run.t_end_s'");
  EXPECT_EQ(error_of([&] { f.numbers("load.time_s"); }), "m.toml: missing key 'load.time_s'");
}

TEST(InputFile, WrongTypeNamesKeyAndLine) {
  const auto f = InputFile::parse(
      "# types\n[run]\nt_end_s = \"500\"\nmixed = [1, \"a\"]\nn = 3\n", "t.toml");
  EXPECT_EQ(error_of([&] { f.number("run.t_end_s"); }), "t.toml:3: 'run.t_end_s' must be a number");
  // A fallback does not excuse a value of the wrong type.
  EXPECT_EQ(error_of([&] { f.number("run.t_end_s", 1.0); }),
            "t.toml:3: 'run.t_end_s' must be a number");
  EXPECT_EQ(error_of([&] { f.numbers("run.mixed"); }),
            "t.toml:4: 'run.mixed' must be an array of numbers");
  EXPECT_EQ(error_of([&] { f.numbers("run.n"); }), "t.toml:5: 'run.n' must be an array of numbers");
  EXPECT_EQ(error_of([&] { f.text("run.n", ""); }), "t.toml:5: 'run.n' must be a string");
  EXPECT_EQ(error_of([&] { f.flag("run.n", false); }), "t.toml:5: 'run.n' must be true or false");
}

TEST(InputFile, KeyWithoutItsUnitIsRejectedWithLineAndSuggestion) {
  const auto f = InputFile::parse("# sim\n[run]\nt_end = 500\n", "sim.toml");
  EXPECT_EQ(f.number("run.t_end_s", 100.0), 100.0);  // absent, but now a known name
  EXPECT_EQ(error_of([&] { f.reject_unused(); }),
            "sim.toml:3: unknown key 'run.t_end'; did you mean 'run.t_end_s'?");
}

TEST(InputFile, EveryUnusedKeyIsReportedOnceInFileOrder) {
  const auto f = InputFile::parse(
      "[run]\nt_end_s = 1\noutput_intervall_s = 0.5\n[battery]\nsoc0_1 = 0.5\ncolour = \"red\"\n",
      "u.toml");
  f.number("run.t_end_s");
  f.number("run.output_interval_s", 1.0);
  f.number("battery.soc0_1");
  const std::string msg = error_of([&] { f.reject_unused(); });
  EXPECT_EQ(msg,
            "u.toml:3: unknown key 'run.output_intervall_s'; did you mean 'run.output_interval_s'?\n"
            "u.toml:6: unknown key 'battery.colour'");
  EXPECT_THROW(f.reject_unused(), ModelError);  // the command line's exit code 2
}

TEST(InputFile, NonAsciiOutsideStringsIsRejectedWithItsLine) {
  const std::string expected = "r.toml:3: non-ASCII character outside a string or comment";
  EXPECT_EQ(error_of([] { InputFile::parse("[battery]\nsoc0_1 = 0.5\nR = 0.1 Ω\n", "r.toml"); }),
            expected);
  EXPECT_EQ(error_of([] { InputFile::parse("[battery]\n\nR_Ω = 0.1\n", "r.toml"); }), expected);
  // A '#' inside a string starts no comment.
  EXPECT_EQ(error_of([] { InputFile::parse("[a]\ns = \"#\"\nT = 25 °C\n", "r.toml"); }), expected);
  // An unterminated string ends at its line, so later lines are still checked.
  EXPECT_EQ(error_of([] { InputFile::parse("[a]\ns = \"open\nT = 25 °C\n", "r.toml"); }), expected);
}

TEST(InputFile, NonAsciiInCommentsAndStringsIsAccepted) {
  const auto f = InputFile::parse(
      "# 25 °C\n"
      "[a]\n"
      "T_K = 298.15  # 25 °C\n"
      "name = \"Ω load\"\n"
      "literal = 'µ'\n"
      "quoted = \"\\\"Ω\\\"\"\n"
      "block = \"\"\"\nΩ \"\" §\"\"\"\n"
      "\"key Ω\" = 1\n",
      "ok.toml");
  EXPECT_EQ(f.number("a.T_K"), 298.15);
  EXPECT_EQ(f.text("a.name", ""), "Ω load");
  EXPECT_EQ(f.text("a.literal", ""), "µ");
  EXPECT_EQ(f.text("a.quoted", ""), "\"Ω\"");
  EXPECT_EQ(f.text("a.block", ""), "Ω \"\" §");
  EXPECT_EQ(f.number("a.key Ω"), 1.0);
}

// toml++ 3.3.0 has undefined behaviour on a non-ASCII character right after a
// (line-ending) backslash in a multi-line basic string (upstream issue #190).
TEST(InputFile, NonAsciiAfterLineEndingBackslashIsRejected) {
  EXPECT_EQ(error_of([] { InputFile::parse("[a]\ns = \"\"\"\\\n  §\"\"\"\n", "b.toml"); }),
            "b.toml:3: non-ASCII character right after a backslash in a multi-line string"
            " (write it as a \\u escape)");
  const auto f = InputFile::parse("s = \"\"\"a \\\n  b §\"\"\"\n", "b.toml");
  EXPECT_EQ(f.text("s", ""), "a b §");
}

TEST(InputFile, SyntaxErrorReportsLineAndColumn) {
  const std::string msg = error_of(
      [] { InputFile::parse("[run]\nt_end_s = 500\noutput_interval_s = \n", "s.toml"); });
  EXPECT_EQ(msg.rfind("s.toml:3:", 0), 0u) << msg;
  const std::string duplicate =
      error_of([] { InputFile::parse("[run]\nt_end_s = 1\nt_end_s = 2\n", "s.toml"); });
  EXPECT_EQ(duplicate.rfind("s.toml:3:", 0), 0u) << duplicate;
  EXPECT_NE(duplicate.find("t_end_s"), std::string::npos) << duplicate;
}

TEST(InputFile, SetOverridesScalarsAndRejectsUnknownKeys) {
  auto f = InputFile::parse(kSim1, "sim1.toml");
  f.set("run.t_end_s", 10.0);
  f.set("noise.seed", 7.0);
  EXPECT_EQ(f.number("run.t_end_s"), 10.0);
  EXPECT_EQ(f.number("noise.seed"), 7.0);
  EXPECT_EQ(error_of([&] { f.set("run.t_end", 1.0); }),
            "sim1.toml: cannot set unknown key 'run.t_end'; did you mean 'run.t_end_s'?");
  EXPECT_EQ(error_of([&] { f.set("load.power_W", 1.0); }),
            "sim1.toml:7: cannot set 'load.power_W': it is not a number");
}

TEST(InputFile, ScalarsListsNumericLeavesInFileOrder) {
  const auto f = InputFile::parse(
      "[z]\nb = 1\na = 2.5\nname = \"x\"\nxs = [1, 2]\n[a]\ninline = { y = 4, x = 3 }\n", "o.toml");
  const std::vector<std::pair<std::string, double>> expected = {
      {"z.b", 1.0}, {"z.a", 2.5}, {"a.inline.y", 4.0}, {"a.inline.x", 3.0}};
  EXPECT_EQ(f.scalars(), expected);
}

TEST(InputFile, LoadReadsAFileAndNamesThePathInErrors) {
  const std::filesystem::path dir =
      std::filesystem::path(::testing::TempDir()) / "fchps_scenario_file_test";
  std::filesystem::create_directories(dir);
  const std::string good = (dir / "good.toml").string(), bad = (dir / "bad.toml").string();
  std::ofstream(good) << kSim1;
  std::ofstream(bad) << "[run]\nt_end_s = = 1\n";

  const auto f = InputFile::load(good);
  EXPECT_EQ(f.source(), good);
  EXPECT_EQ(f.numbers("load.power_W"), (std::vector<double>{20e3, 25e3, 30e3}));
  EXPECT_EQ(f.line("noise.seed"), 13);

  const std::string syntax = error_of([&] { InputFile::load(bad); });
  EXPECT_EQ(syntax.rfind(bad + ":2:", 0), 0u) << syntax;

  const std::string missing = (dir / "no_such.toml").string();
  EXPECT_EQ(error_of([&] { InputFile::load(missing); }),
            missing + ": cannot open scenario file: No such file or directory");
  const std::string directory = error_of([&] { InputFile::load(dir.string()); });
  EXPECT_EQ(directory.rfind(dir.string() + ": cannot read scenario file", 0), 0u) << directory;
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace fchps
