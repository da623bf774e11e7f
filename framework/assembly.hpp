// Flattening: a component tree becomes one DAE F(t, y, y') = 0 with
//  - global unknowns (connected across variables merged into one, through
//    variables one per port, signal inputs aliased to the driving output),
//  - one row block per atomic component plus one "flows sum to zero" row per
//    connection set and through variable,
//  - a CSC sparsity pattern fixed once (structural union of all branches),
//  - per-component column colourings so that the Jacobian
//    J(:, j) = a_j dF/dy_j + b_j dF/dy'_j comes from ceil(colours/8)
//    residual sweeps on Jet, each entry written into a precomputed CSC slot.
// With a_j = 1, b_j = cj this is IDA's matrix; other choices serve the
// consistent-initialisation and steady-state Newton solves.
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <unordered_map>
#include <vector>

#include "fchps/framework/model.hpp"
#include "fchps/framework/sparsity.hpp"

namespace fchps {

struct Unknown {
  std::string name;                  // path of the first port/variable that defines it
  std::vector<std::string> aliases;  // other names of the same unknown (connected across vars)
  std::string unit;
  double nominal = 1.0;
  double abs_tol = 0.0;
  Sign sign = Sign::None;
  bool differential = false;  // its derivative appears in some equation
  double min = -std::numeric_limits<double>::infinity();  // the physical range (VarOptions::min, max)
  double max = std::numeric_limits<double>::infinity();
};

class Assembly {
 public:
  // Flattens `root` and runs every structural check; throws ModelError.
  explicit Assembly(const Component& root);
  // A single component with every local variable its own unknown and no
  // balance checks: the harness for per-component Jacobian tests.
  static Assembly isolated(const AtomicComponent& component);

  Assembly(const Assembly&) = delete;
  Assembly& operator=(const Assembly&) = delete;
  Assembly(Assembly&&) = default;

  int size() const { return static_cast<int>(unknowns_.size()); }
  int equation_count() const { return static_cast<int>(equations_.size()); }
  const std::vector<Unknown>& unknowns() const { return unknowns_; }
  const std::vector<std::string>& equation_names() const { return equations_; }
  const SparsityPattern& pattern() const { return pattern_; }
  const SparsityPattern& incidence() const { return incidence_; }
  int differential_count() const;
  int component_count() const { return static_cast<int>(leaves_.size()); }
  int max_colors() const;    // largest colour count of any component
  int total_sweeps() const;  // Jet residual evaluations per Jacobian
  // Global unknown of a variable name or alias (-1 if none).
  int find(const std::string& name) const;
  std::vector<std::string> all_names() const;

  // The components' observables by full path (and composite aliases of them).
  struct ObservableRef {
    std::string name;
    const Observable* observable = nullptr;
    int32_t leaf = 0;
  };
  const std::vector<ObservableRef>& observables() const { return observables_; }
  int find_observable(const std::string& name) const;  // -1 if none
  double observable_value(int k, const double* y) const;
  // A discrete state by its path ("power_ctrl.solves"), -1 if none.
  int find_discrete(const std::string& path) const;

  // Initial values and guesses from the components (after parameters are set).
  void start_values(double* y, double* yp) const;
  std::vector<double>& discrete() { return discrete_; }
  const std::vector<double>& discrete() const { return discrete_; }
  void reset_discrete(double t0 = 0.0);

  // Hot path: no allocation, no name lookup.
  void residual(double t, const double* y, const double* yp, double* r) const;
  void jacobian(double t, const double* y, const double* yp, const double* a, const double* b,
                double* values) const;
  // dF/dy' alone at (t, y, yp) on the same pattern (zero where F does not
  // depend on y'): with the Jacobian dF/dy + cj dF/dy' at one cj, the
  // Jacobian at any other cj without a new evaluation. Costs only the
  // components with derivatives in their equations, most in one sweep.
  void mass_matrix(double t, const double* y, const double* yp, double* values) const;
  // Hand-written component Jacobians replace AD where they exist (default);
  // switch off to compare the two.
  void use_hand_jacobians(bool on) { use_hand_jacobians_ = on; }
  // Colored finite differences over the same pattern (fallback and test
  // oracle). r0 = F(t, y, yp) must be supplied for the forward scheme.
  void jacobian_fd(double t, const double* y, const double* yp, const double* a, const double* b,
                   double* values, bool central) const;

  // Events: per component access for the solver.
  struct Leaf {
    const AtomicComponent* component = nullptr;
    int32_t row0 = 0;                 // first global equation
    int32_t discrete0 = 0;            // first discrete state
    int32_t root0 = 0;                // first root function
    std::vector<int32_t> global;      // local variable -> global unknown
    // The first unknown when the locals are consecutive unknowns (a cell's
    // hundreds of locals usually are): the residual then reads y in place
    // instead of gathering. -1 otherwise.
    int32_t contiguous_from = -1;
    // False when no residual row depends on a y' (the trace says so): the
    // residual then gets zeros for y' instead of a gathered copy.
    bool reads_derivatives = true;
    // AD colouring (distinct global columns of this component).
    std::vector<int32_t> cols;        // distinct global columns
    std::vector<int32_t> local_col;   // local variable -> index in cols
    struct Entry { int32_t row; int32_t lane; int64_t slot; };  // row local, lane of its column's colour
    struct Seed { int32_t var; int32_t lane; };  // a local variable seeded in one sweep
    // The non-zeros and seeds of the AD sweeps (colour / 8), grouped by
    // sweep: sweep s has entries [entry_begin[s], entry_begin[s+1]) and
    // seeds [seed_begin[s], seed_begin[s+1]).
    struct Sweeps {
      std::vector<Entry> entries;
      std::vector<int32_t> entry_begin;
      std::vector<Seed> seeds;
      std::vector<int32_t> seed_begin;
      std::vector<int32_t> entry_col;  // global column of each entry
      int colors = 0;
      int count() const { return static_cast<int>(entry_begin.size()) - 1; }
    };
    // dF/dy and dF/dy' together, coloured over the rows that are not
    // constant_jacobian: those decide the number of sweeps.
    Sweeps jacobian_sweeps;
    Sweeps mass_sweeps;      // dF/dy' alone (mass_matrix), coloured over the y' columns
    // The constant_jacobian rows, coloured over those rows alone; their
    // dF/dy and dF/dy' (in constant_sweeps' order) evaluated once per run
    // (see forget_constant_parts), then each Jacobian writes a dF/dy + b dF/dy'.
    Sweeps constant_sweeps;
    mutable std::vector<double> constant_dy, constant_dyp;
    // A constant_mass() component's entries of dF/dy', in mass_sweeps' order, once evaluated.
    mutable std::vector<double> mass_values;
    // For hand-written Jacobians: (local variable, slot) per local row.
    std::vector<int32_t> row_begin;
    std::vector<std::pair<int32_t, int64_t>> row_entries;
    bool hand_jacobian = false;  // the component writes its own (asked once, at set-up)
  };
  const std::vector<Leaf>& leaves() const { return leaves_; }
  // Drops the constant parts evaluated so far (constant_mass() components'
  // dF/dy', constant_jacobian rows): the next evaluation takes them afresh.
  // A Simulation calls it at its start, so parameters set between runs count.
  void forget_constant_parts() const;
  // False: the constant_jacobian rows are evaluated at every Jacobian, as
  // the other rows (tests compare the two).
  void keep_constant_rows(bool keep) { keep_constant_rows_ = keep; }
  int root_count() const { return root_count_; }
  void roots(double t, const double* y, const double* yp, double* g) const;
  // One leaf's residual rows and root functions with the discrete states
  // `discrete` (the whole vector, as discrete()): an event changes only the
  // leaves whose discrete states it sets, so comparing those leaves before
  // and after it tells whether the event left the DAE as it was.
  void leaf_residual(const Leaf& leaf, double t, const double* y, const double* yp, const double* discrete,
                     double* rows) const;
  void leaf_roots(const Leaf& leaf, double t, const double* y, const double* yp, const double* discrete,
                  double* g) const;
  // AtomicComponent::check_output of one leaf at (t, y, yp).
  void check_output(const Leaf& leaf, double t, const double* y, const double* yp, OutputWarnings& w) const;

 private:
  Assembly() = default;
  // Flattening, in steps (assembly.cpp): collect the atomic components and
  // connections, merge connection sets, number the unknowns and row blocks,
  // name the flow rows, check the references, alias exposed ports, index
  // the names.
  struct Connections;
  void flatten(const Component& root);
  void collect_observables(const Component& root);
  static Connections collect(const Component& root);
  static void merge_connection_sets(Connections& c);
  void number_unknowns(Connections& c);
  void name_flow_rows(Connections& c);
  void check_references(Connections& c) const;
  void alias_exposed_ports(const Component& root);
  void index_names();
  // Pattern and colouring: trace the components, colour each one's columns,
  // size the hot path's scratch; then the structural check and the global
  // colouring of the finite-difference Jacobian.
  struct Traced;
  void build_pattern();
  Traced trace_patterns();
  void color_components(Traced& t);
  void prepare_hot_path(const Traced& t);
  void check_structure() const;
  void color_columns() const;
  // The leaf's local values: y and yp in place, or gathered into xd_, xpd_
  // (y' as zeros_ when not with_derivatives).
  std::pair<const double*, const double*> gather(const Leaf& L, const double* y, const double* yp,
                                                 bool with_derivatives = true) const;
  void evaluate_zeroed(const Leaf& L, double t, const double* y, const double* yp, const double* discrete,
                       double* rows) const;
  bool hand_jacobian(const Leaf& L, double t, const double* y, const double* yp, const double* a, const double* b,
                     double* values) const;
  void ad_sweeps(const Leaf& L, const Leaf::Sweeps& sweeps, double t, const double* y, const double* yp,
                 const double* a, const double* b, double* values) const;
  void constant_rows(const Leaf& L, double t, const double* y, const double* yp, const double* a, const double* b,
                     double* values) const;

  std::vector<Unknown> unknowns_;
  std::vector<std::string> equations_;
  std::vector<Leaf> leaves_;
  std::vector<std::vector<int32_t>> flow_sets_;  // through unknowns summed in each flow row
  int32_t flow_row0_ = 0;
  std::vector<std::vector<int64_t>> flow_slots_;
  SparsityPattern pattern_;    // what KLU factors: the incidence, no always-zero entries
  SparsityPattern incidence_;  // where equations really depend on unknowns
  std::vector<double> discrete_, discrete_initial_;
  int root_count_ = 0;
  bool use_hand_jacobians_ = true;
  bool keep_constant_rows_ = true;
  std::unordered_map<std::string, int> by_name_;
  std::vector<ObservableRef> observables_;
  // Global distance-2 colouring for the finite-difference Jacobian, made at
  // its first use (tests and benchmarks; a run never differences).
  mutable std::vector<int32_t> fd_color_;
  mutable int32_t fd_colors_ = 0;
  mutable bool fd_colored_ = false;
  // Scratch for the hot path, sized once.
  mutable std::vector<double> xd_, xpd_;
  std::vector<double> zeros_, ones_;  // seeds for the mass part; zeros_ also the y' of residuals that read none
  mutable std::vector<Jet> xj_, xpj_, rj_;
  mutable std::vector<double> fd_y_, fd_yp_, fd_r1_, fd_r2_;
};

}  // namespace fchps
