// The components' output warnings in a scenario run (app/run.cpp):
// summary.json carries them as "warnings": [...] (an empty list when there
// are none) and each is printed once on stderr.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "fchps/app/run.hpp"

namespace fchps {
namespace {

namespace fs = std::filesystem;

nlohmann::json run_and_read(const KeyValues& sets, const std::string& name, RunOutcome& out, std::string& err) {
  const fs::path dir = fs::temp_directory_path() / ("fchps_run_warnings_test_" + name);
  fs::remove_all(dir);
  ::testing::internal::CaptureStderr();
  out = run_scenario({"cell-discharge", sets, {}, dir.string()});
  err = ::testing::internal::GetCapturedStderr();
  std::ifstream in(dir / "summary.json");
  const auto j = nlohmann::json::parse(in);
  fs::remove_all(dir);
  return j;
}

TEST(RunWarnings, SummaryJsonListsEachWarningOnceAndStderrShowsIt) {
  RunOutcome out;
  std::string err;
  // The old uniform radial grid at 40C: ~100 mV off, the P2D cell's check says so.
  const auto j = run_and_read({{"c_rate", "40"}, {"cell.r_spacing", "uniform"}}, "coarse", out, err);
  ASSERT_EQ(out.status, "ok") << out.message;
  ASSERT_EQ(out.warnings.size(), 1u);
  ASSERT_TRUE(j["warnings"].is_array());
  ASSERT_EQ(j["warnings"].size(), 1u);
  EXPECT_EQ(j["warnings"][0].get<std::string>(), out.warnings[0]);
  EXPECT_NE(out.warnings[0].find("battery cell 'cell': the radial grid (11 nodes, uniform)"), std::string::npos)
      << out.warnings[0];
  const std::string line = "warning: " + out.warnings[0];
  const auto at = err.find(line);
  EXPECT_NE(at, std::string::npos) << err;
  EXPECT_EQ(err.find(line, at + 1), std::string::npos) << "printed more than once";
  // The default grid: an empty list, nothing on stderr.
  const auto d = run_and_read({{"c_rate", "40"}}, "default", out, err);
  ASSERT_TRUE(d["warnings"].is_array());
  EXPECT_TRUE(d["warnings"].empty());
  EXPECT_EQ(err.find("warning:"), std::string::npos) << err;
}

}  // namespace
}  // namespace fchps
