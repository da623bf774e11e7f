// The gas connector for the reactant-flow model (docs/references/fuel-cell.md
// §1; the § in components/gas/ are its sections).
//
//   across : T [K] and the partial pressures p_O2, p_N2, p_H2, p_v [Pa] of
//            the gas phase (total pressure p = sum of the four; p_v is water
//            vapour). Partial pressures are what the volume equations produce
//            (p_i = m_i R T/(M_i V), §1.7/§1.9) and what the stack reads.
//   through: species mass flows W_O2, W_N2, W_H2, W_v [kg/s] and the
//            temperature-weighted mass flow WT = sum_i W_i T_upstream
//            [kg K/s], all positive INTO the component. WT is the enthalpy
//            flow divided by the (constant) c_p: the supply manifold's energy
//            balance dp/dt = gamma R_a/V (W_in T_in - W_out T) (§1.5) is
//            gamma R_a/V * WT, and no c_p needs a second home.
//
// Five across and five through variables: the framework requires as many of
// each per connection set. Volumes own the across variables; flow elements
// own the flows and carry the upstream composition, so every species is
// conserved exactly at every connection (one "sum = 0" row per species).
#pragma once

#include <array>
#include <cmath>
#include <memory>
#include <utility>
#include <vector>

#include "fchps/components/gas/medium.hpp"
#include "fchps/framework/model.hpp"

namespace fchps::gas {

// The Faraday constant by its former gas-domain name (systems/figures.cpp);
// new code uses kFaradayConstant (physical_constants.hpp).
inline constexpr double F_faraday = kFaradayConstant;

inline const PortType& gas_port_type() {
  static const PortType type{"gas",
                             {{"T", PortVarKind::Across, "K", 300.0},
                              {"p_O2", PortVarKind::Across, "Pa", 1e5},
                              {"p_N2", PortVarKind::Across, "Pa", 1e5},
                              {"p_H2", PortVarKind::Across, "Pa", 1e5},
                              {"p_v", PortVarKind::Across, "Pa", 1e5},
                              {"W_O2", PortVarKind::Through, "kg/s", 1e-2},
                              {"W_N2", PortVarKind::Through, "kg/s", 1e-2},
                              {"W_H2", PortVarKind::Through, "kg/s", 1e-2},
                              {"W_v", PortVarKind::Through, "kg/s", 1e-2},
                              {"WT", PortVarKind::Through, "kg.K/s", 10.0}},
                             /*needs_reference=*/false,
                             ""};
  return type;
}

class GasPort : public Port {
 public:
  GasPort(Component& owner, std::string name)
      : Port(owner, std::move(name), gas_port_type()),
        T(var(0)),
        p{var(1), var(2), var(3), var(4)},
        W{var(5), var(6), var(7), var(8)},
        WT(var(9)) {}
  Var T;
  std::array<Var, kSpecies> p;  // partial pressures [Pa]
  std::array<Var, kSpecies> W;  // species mass flows into the component [kg/s]
  Var WT;                       // sum_i W_i T_upstream into the component [kg K/s]
};

// ---------------------------------------------------------------- helpers
// Smooth positive part: x for x >> delta, delta/2 at 0, never negative; keeps
// logs, roots and quotients finite with finite derivatives (bias delta^2/(4x)).
// For x < 0 the algebraically equal form delta^2 / (2 (r - x)) avoids the
// cancellation x + r (which would make value and AD derivative pure rounding).
template <class T>
T smooth_positive(const T& x, double delta) {
  const T r = sqrt(x * x + delta * delta);
  return select(value_of(x) >= 0.0, 0.5 * (x + r), 0.5 * delta * delta / (r - x));
}
// Smooth min(a, b) with the same regularisation (the vapour cap of §1.7).
template <class T>
T smooth_min(const T& a, const T& b, double delta) {
  return a - smooth_positive(a - b, delta);
}

// Smooth unit step: 0 for x << x0, 1 for x >> x0, width w (tanh blend); it
// replaces a jump between two fits where IDA must not see a discontinuity.
template <class T>
T smooth_step(const T& x, double x0, double w) {
  return 0.5 * (1.0 + tanh((x - x0) / w));
}

template <class T>
T total_pressure(const Local<T>& e, const GasPort& g) {
  return e(g.p[O2]) + e(g.p[N2]) + e(g.p[H2]) + e(g.p[H2O]);
}

// Mass fractions of the gas at a port: X_i = M_i p_i / sum_j M_j p_j. For the
// cathode this is the split of §1.7 (x_O2,ca/(1+omega), omega/(1+omega), ...).
template <class T>
std::array<T, kSpecies> mass_fractions(const Local<T>& e, const GasPort& g) {
  std::array<T, kSpecies> X;
  T sum = T(1e-9);  // [Pa kg/mol]; a floor for an empty port, ~1e-13 of any real gas
  for (int i = 0; i < kSpecies; ++i) sum = sum + kMolarMass[i] * e(g.p[i]);
  for (int i = 0; i < kSpecies; ++i) X[i] = kMolarMass[i] * e(g.p[i]) / sum;
  return X;
}

// A parameter that a part owns, or, inside a system that keeps one run-time
// value for several parts (the stack temperature fc.T_st), reads from there:
// then the part has no parameter of its own by that name, and the value has
// one home. Passed to constructors as a number or as that shared Parameter.
struct ParameterSource {
  ParameterSource(double v) : value(v) {}                          // implicit: the part owns it
  ParameterSource(const Parameter& p) : value(p()), shared(&p) {}  // implicit: the part reads p
  double value;
  const Parameter* shared = nullptr;
};
class SharedParameter {
 public:
  SharedParameter(Component& owner, std::string name, ParameterSource source, std::string unit,
                  std::string description, Bounds bounds = {}) {
    if (source.shared) {
      p_ = source.shared;
    } else {
      own_ = std::make_unique<Parameter>(owner, std::move(name), source.value, std::move(unit),
                                         std::move(description), bounds);
      p_ = own_.get();
    }
  }
  double operator()() const { return (*p_)(); }
  const Parameter& parameter() const { return *p_; }  // its own or the shared one
  bool is_shared() const { return !own_; }

 private:
  std::unique_ptr<Parameter> own_;
  const Parameter* p_ = nullptr;
};

// Equations of a flow element carrying the total mass flow W (positive from a
// to b) with the composition and temperature of the upstream port. The sign
// test is a select, so the pattern holds both directions. eqs: 10 rows.
template <class T>
void transport(Local<T>& e, const EqArray& eqs, const GasPort& a, const GasPort& b, const T& W) {
  const auto Xa = mass_fractions(e, a);
  const auto Xb = mass_fractions(e, b);
  const bool forward = value_of(W) >= 0.0;
  for (int i = 0; i < kSpecies; ++i) {
    const T Wi = W * select(forward, Xa[i], Xb[i]);
    e[eqs[i]] = e(a.W[i]) - Wi;               // leaves the upstream volume at a
    e[eqs[kSpecies + 1 + i]] = e(b.W[i]) + Wi;  // enters the volume at b
  }
  const T WT = W * select(forward, e(a.T), e(b.T));
  e[eqs[kSpecies]] = e(a.WT) - WT;
  e[eqs[2 * kSpecies + 1]] = e(b.WT) + WT;
}

// Equations of a zero-volume, zero-pressure-drop element: the gas state at a
// equals the one at b (5 rows).
template <class T>
void same_state(Local<T>& e, const EqArray& eqs, const GasPort& a, const GasPort& b) {
  e[eqs[0]] = e(a.T) - e(b.T);
  for (int i = 0; i < kSpecies; ++i) e[eqs[1 + i]] = e(a.p[i]) - e(b.p[i]);
}

// Start guess of a zero-volume element's two ports: whichever side is still
// unset (T = 0) takes the other side's state, so that a chain of such
// elements inherits the volume's state (components start in the order they
// were added: add the volume first).
inline void start_same_state(double* x, const GasPort& a, const GasPort& b) {
  const bool a_unset = x[a.T.index] == 0.0, b_unset = x[b.T.index] == 0.0;
  if (a_unset == b_unset) return;
  const GasPort& from = a_unset ? b : a;
  const GasPort& to = a_unset ? a : b;
  x[to.T.index] = x[from.T.index];
  for (int i = 0; i < kSpecies; ++i) x[to.p[i].index] = x[from.p[i].index];
}

// Start guesses for unknowns given explicitly by one equation each,
// e[eq] = x(var) - f(other unknowns): one pass x(var) -= residual makes those
// rows hold at the start point (flows from the start pressures, outputs), so
// Newton starts close to consistency. Not on the hot path (allocates).
template <class C>
void start_explicit(const C& c, double* x, const std::vector<std::pair<Eq, Var>>& rows) {
  std::vector<double> xp(c.variable_count(), 0.0), r(c.equation_count(), 0.0);
  Local<double> e(0.0, x, xp.data(), r.data(), nullptr);
  c.template equations<double>(e);
  for (const auto& [eq, v] : rows)
    if (std::isfinite(r[eq.index])) x[v.index] -= r[eq.index];  // e.g. all-zero pressures in isolation
}
// The (row, flow) pairs of a two-port flow element written with transport().
inline std::vector<std::pair<Eq, Var>> transport_rows(const EqArray& eqs, const GasPort& a, const GasPort& b) {
  std::vector<std::pair<Eq, Var>> rows;
  for (int i = 0; i < kSpecies; ++i) {
    rows.push_back({eqs[i], a.W[i]});
    rows.push_back({eqs[kSpecies + 1 + i], b.W[i]});
  }
  rows.push_back({eqs[kSpecies], a.WT});
  rows.push_back({eqs[2 * kSpecies + 1], b.WT});
  return rows;
}

// A port that takes no flow at all (a pressure tap): 5 rows.
template <class T>
void no_flow(Local<T>& e, const EqArray& eqs, const GasPort& g) {
  for (int i = 0; i < kSpecies; ++i) e[eqs[i]] = e(g.W[i]);
  e[eqs[kSpecies]] = e(g.WT);
}

// Set the across variables of a port from a temperature and partial pressures
// (5 rows): what a volume or boundary contributes for its port flows.
template <class T>
void set_state(Local<T>& e, const EqArray& eqs, const GasPort& g, const T& temperature,
               const std::array<T, kSpecies>& partial) {
  e[eqs[0]] = e(g.T) - temperature;
  for (int i = 0; i < kSpecies; ++i) e[eqs[1 + i]] = e(g.p[i]) - partial[i];
}

// Start values of a port's across variables (for component start()).
inline void start_state(double* x, const GasPort& g, double temperature, const std::array<double, kSpecies>& partial) {
  x[g.T.index] = temperature;
  for (int i = 0; i < kSpecies; ++i) x[g.p[i].index] = partial[i];
}

// Partial pressures of humid air with dry O2 mole fraction y_O2 and vapour
// mole fraction y_v at total pressure p (ambient, supply manifold, §1.6).
template <class T>
std::array<T, kSpecies> humid_air(const T& p, double y_O2_dry, double y_v) {
  return {y_O2_dry * (1.0 - y_v) * p, (1.0 - y_O2_dry) * (1.0 - y_v) * p, 0.0 * p, y_v * p};
}

}  // namespace fchps::gas
