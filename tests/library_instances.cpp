#include "library_instances.hpp"

#include <set>

#include "fchps/components/control/ekf_block.hpp"
#include "fchps/components/control/ekf_sensitivity_block.hpp"
#include "fchps/components/control/lqr_block.hpp"
#include "fchps/components/library.hpp"

namespace fchps::testing {

namespace {

// A one-state model for the EKF block.
struct Decay {
  static constexpr int nx = 1, nu = 1, ny = 1;
  template <class T> void f(const T* x, const double* u, T* dxdt) const { dxdt[0] = u[0] - x[0]; }
  template <class T> void h(const T* x, const double*, T* y) const { y[0] = x[0]; }
};
using DecayEKF = control::EKFBlock<Decay>;
// The same model with a rate parameter, for the sensitivity block.
struct RateDecay {
  static constexpr int nx = 1, nu = 1, ny = 1;
  Dual<1> rate;
  template <class T> void f(const T* x, const double* u, T* dxdt) const { dxdt[0] = u[0] - rate * x[0]; }
  template <class T> void h(const T* x, const double*, T* y) const { y[0] = x[0]; }
};
struct FirstState {
  template <class T> T operator()(const T* x) const { return x[0]; }
};
using RateSensitivity = control::EKFSensitivityBlock<RateDecay, 1, FirstState>;
// A scheduled scalar plant for the LQR block.
struct ScalarPlant {
  static constexpr int nx = 1, nu = 1, ns = 1;
  template <class T> void f(const T* x, const T* u, const double* s, T* dxdt) const { dxdt[0] = s[0] * x[0] + u[0]; }
  void equilibrium(const double* s, double* x_bar, double* u_bar) const {
    x_bar[0] = 1.0;
    u_bar[0] = -s[0];
  }
};
using ScalarLQR = control::LQRBlock<ScalarPlant>;

void add_atomic(std::vector<LibraryInstance>& out, const std::string& label, std::shared_ptr<Component> c) {
  const auto* a = dynamic_cast<const AtomicComponent*>(c.get());
  out.push_back({label, std::move(c), a});
}

}  // namespace

std::vector<LibraryInstance> library_instances() {
  std::vector<LibraryInstance> out;
  const ComponentRegistry& lib = component_library();
  std::set<std::string> registered;
  for (const auto& t : lib.types()) registered.insert(t.name);
  std::set<std::string> covered;  // atomic types already in the list
  for (const auto& t : lib.types()) {
    std::vector<std::vector<std::pair<std::string, std::string>>> sets = {{}};
    sets.insert(sets.end(), t.examples.begin(), t.examples.end());
    for (const auto& example : sets) {
      GivenValues given;
      std::string label = t.name;
      for (const auto& [k, v] : example) {
        given.give_text("x." + k, v, "example");
        label += " " + k + "=" + v;
      }
      std::shared_ptr<Component> c = t.make("x", given, "x.");
      for (const auto& key : given.unused()) {
        Parameter* p = c->parameter_by_key(key.substr(2));
        if (!p) throw std::logic_error(label + ": example key '" + key + "' is neither argument nor parameter");
        double x = 0;
        parse_double(std::get<std::string>(given.peek(key)->value), x);
        p->set(x);
      }
      if (dynamic_cast<const AtomicComponent*>(c.get())) {
        add_atomic(out, label, c);
        covered.insert(c->type_name());
        continue;
      }
      // A composite: the parts no registered type covers (a filter's EKF block, its SOC output).
      c->visit([&](const Component& part) {
        const auto* a = dynamic_cast<const AtomicComponent*>(&part);
        if (a && !registered.count(a->type_name()) && covered.insert(label + "/" + a->type_name()).second)
          out.push_back({label + " / " + a->path(), c, a});
      });
    }
  }
  add_atomic(out, "control.EKF (test model)",
             std::make_shared<DecayEKF>("x", Decay{}, DecayEKF::Filter::Options{0.1}, DecayEKF::Vx(1.0),
                                        DecayEKF::Mx(1.0), DecayEKF::Mx(0.01), DecayEKF::My(0.1)));
  add_atomic(out, "control.EKF ramp (test model)",
             std::make_shared<DecayEKF>("x", Decay{}, DecayEKF::Filter::Options{0.1}, DecayEKF::Vx(1.0),
                                        DecayEKF::Mx(1.0), DecayEKF::Mx(0.01), DecayEKF::My(0.1),
                                        DecayEKF::OutputHold::Ramp));
  add_atomic(out, "control.EKFSensitivity (test model)",
             std::make_shared<RateSensitivity>("x", RateDecay{Dual<1>(1.0)}, control::EkfOptions{0.1},
                                               Eigen::Matrix<double, 1, 1>(1.0), Eigen::Matrix<double, 1, 1>(1.0),
                                               Eigen::Matrix<double, 1, 1>(0.01), Eigen::Matrix<double, 1, 1>(0.1),
                                               FirstState{}));
  add_atomic(out, "control.LQR periodic (test model)",
             std::make_shared<ScalarLQR>("x", ScalarPlant{}, Eigen::MatrixXd::Identity(1, 1),
                                         Eigen::MatrixXd::Identity(1, 1), 0.1, std::vector<double>{-2.0},
                                         std::vector<double>{2.0}));
  add_atomic(out, "control.LQR on roots (test model)",
             std::make_shared<ScalarLQR>("x", ScalarPlant{}, Eigen::MatrixXd::Identity(1, 1),
                                         Eigen::MatrixXd::Identity(1, 1), 0.0, std::vector<double>{-2.0},
                                         std::vector<double>{2.0}, 0.01, std::vector<double>{0.5}));
  return out;
}

}  // namespace fchps::testing
