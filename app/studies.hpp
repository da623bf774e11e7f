// The paper's studies as sweep plans, and their reports.
//   robustness: Table 2, the EKF's sensitivity to its own model's parameters
//   grid:       any scenario over the Cartesian product of `--vary key=v1,v2,...`
// Plans are manifests (systems/sweep.hpp), so every study runs the same way
// serially, in Slurm or GNU parallel shards, or under mpirun.
#pragma once

#include <ostream>
#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "fchps/app/sweep.hpp"

namespace fchps {

// Table 2: each filter parameter at -20, -10, +10, +20 %, plus the nominal
// filter against itself and the four +-20 % combinations of c_smax,p and
// c_smax,n (the report's last row is the worst of them). Every run
// carries a nominal shadow filter (ekf.nominal_shadow = 1) for eq. (27).
Manifest plan_robustness(const std::string& scenario, const KeyValues& base_sets);

struct Vary {
  std::string key;
  std::vector<std::string> values;
};
// "key=v1,v2,v3" -> Vary, with a message naming the flag on bad input.
Vary parse_vary(const std::string& text);
// The Cartesian product of the varied keys (the last varies fastest), each
// point repeated for seeds 1..seeds (set as noise.seed when seeds > 1).
Manifest plan_grid(const std::string& scenario, const KeyValues& base_sets, const std::vector<Vary>& vary, int seeds);

// A study's plan by name: robustness | grid.
Manifest plan_study(const std::string& study, const std::string& scenario, const KeyValues& base_sets,
                    const std::vector<Vary>& vary, int seeds);

// Study-specific tables after a merge (robustness: <stem>-table.csv/.md and a
// plot). Writes nothing for studies without a report.
void write_study_report(const std::string& manifest_path, const Manifest& manifest, const MergeReport& merged,
                        std::ostream& log);

// Merges the rows (sweep.hpp), writes the study's report and prints what
// happened on `out` (hints on `err`). Returns the exit status: 0 when every
// planned scenario has an ok row, 1 when some failed or are missing.
int merge_and_report(const std::string& manifest_path, const Manifest& manifest, std::ostream& out,
                     std::ostream& err);

// `fchps robustness`: plans Table 2 for `scenario` in out_dir (default
// results/robustness; a folder holding a plan with other settings is
// refused), runs what is not done yet (restartable: finished rows are read
// back), merges and writes the report. `log` gets one line per run.
// Returns merge_and_report's exit status.
int robustness_study(const std::string& scenario, const KeyValues& sets, const std::string& out_dir, std::ostream& out,
                     std::ostream& err, const std::function<void(const std::string&)>& log);

// Table 2 as rows: our metric beside the paper's value (NaN where we have no row).
struct RobustnessRow {
  std::string parameter;  // c_smax_p, ..., "c_smax_p+c_smax_n", "nominal"
  std::string variation;  // "-20%" ... ; for the combination e.g. "+20% / -20%"
  double paper_e_pct2;    // the paper's printed value (NaN for the nominal row)
  double e_pct2;          // ours: mean square of the estimates' difference, (SOC %)^2
  double integral_s;      // eq. (27) as printed: int (soc_nom - soc_par)^2 dt
  double max_difference;  // max |soc_nom - soc_par|
  std::string status;
  // The same metric to first order, from the nominal run's AD sensitivities
  // (ekf.sensitivity = 1): eps^2 (1/T) int (100 d soc_hat / d ln p)^2 dt with
  // eps = ln(1 + delta), the row's step in ln p; the cross term for the combined rows.
  double first_order_pct2 = std::nan("");
};
// Table 2's 25 rows and the nominal one; the four c_smax combinations into `combinations` if given.
std::vector<RobustnessRow> robustness_table(const Manifest& manifest, const MergeReport& merged,
                                            std::vector<RobustnessRow>* combinations = nullptr);

}  // namespace fchps
