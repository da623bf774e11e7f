#include "components/catalog.hpp"

#include "components/battery/p2d_cell.hpp"
#include "components/battery/pack.hpp"
#include "components/battery/soc_observer.hpp"
#include "components/battery/spm.hpp"
#include "components/control/continuous.hpp"
#include "components/control/ekf_block.hpp"
#include "components/control/ekf_sensitivity_block.hpp"
#include "components/control/lqr_block.hpp"
#include "components/control/math.hpp"
#include "components/control/nonlinear.hpp"
#include "components/control/profiles.hpp"
#include "components/control/sampled.hpp"
#include "components/control/sampled_pi.hpp"
#include "components/control/sources.hpp"
#include "components/electrical/basic.hpp"
#include "components/fuelcell/air_flow_controller.hpp"
#include "components/fuelcell/performance.hpp"
#include "components/fuelcell/stack.hpp"
#include "components/gas/boundaries.hpp"
#include "components/gas/compressor.hpp"
#include "components/gas/conditioning.hpp"
#include "components/gas/restrictions.hpp"
#include "components/gas/sensors.hpp"
#include "components/gas/volumes.hpp"
#include "components/electrical/cycler.hpp"
#include "components/electrical/dcdc_converter.hpp"
#include "components/electrical/diode.hpp"
#include "components/electrical/power_load.hpp"
#include "components/electrical/sensors.hpp"
#include "components/electrical/sources.hpp"
#include "components/reference/heat2d.hpp"
#include "components/rotational/basic.hpp"
#include "components/rotational/dc_motor.hpp"
#include "components/rotational/sensors.hpp"
#include "components/reference/robertson.hpp"

namespace fchps {

template <class T, class... Args>
static CatalogEntry entry(Args... args) {
  auto make = [=]() -> std::unique_ptr<AtomicComponent> { return std::make_unique<T>("x", args...); };
  return {make()->type_name(), make};
}

// A one-state model for the EKF block's catalog instance.
struct CatalogDecay {
  static constexpr int nx = 1, nu = 1, ny = 1;
  template <class T> void f(const T* x, const double* u, T* dxdt) const { dxdt[0] = u[0] - x[0]; }
  template <class T> void h(const T* x, const double*, T* y) const { y[0] = x[0]; }
};
using CatalogEKF = control::EKFBlock<CatalogDecay>;
// The same model with a rate parameter, for the sensitivity block.
struct CatalogRateDecay {
  static constexpr int nx = 1, nu = 1, ny = 1;
  Dual<1> rate;
  template <class T> void f(const T* x, const double* u, T* dxdt) const { dxdt[0] = u[0] - rate * x[0]; }
  template <class T> void h(const T* x, const double*, T* y) const { y[0] = x[0]; }
};
struct CatalogFirstState {
  template <class T> T operator()(const T* x) const { return x[0]; }
};
using CatalogEKFSensitivity = control::EKFSensitivityBlock<CatalogRateDecay, 1, CatalogFirstState>;

// A scheduled scalar plant for the LQR block's catalog instance.
struct CatalogScalarPlant {
  static constexpr int nx = 1, nu = 1, ns = 1;
  template <class T> void f(const T* x, const T* u, const double* s, T* dxdt) const { dxdt[0] = s[0] * x[0] + u[0]; }
  void equilibrium(const double* s, double* x_bar, double* u_bar) const {
    x_bar[0] = 1.0;
    u_bar[0] = -s[0];
  }
};
using CatalogLQR = control::LQRBlock<CatalogScalarPlant>;

// A static function as a generic lambda, for the catalog.
static auto smooth_square = [](auto u) { return u * u + sin(u); };

const std::vector<CatalogEntry>& component_catalog() {
  static const std::vector<CatalogEntry> catalog = {
      entry<electrical::Ground>(),
      entry<electrical::Resistor>(4.7),
      entry<electrical::Capacitor>(1e-3, 2.0),
      entry<electrical::Inductor>(1e-2, 0.5),
      entry<electrical::Diode>(),
      entry<electrical::ConstantVoltage>(12.0),
      entry<electrical::SignalVoltage>(),
      entry<electrical::ConstantCurrent>(2.0),
      entry<electrical::SignalCurrent>(),
      entry<electrical::PowerLoad>(),
      entry<electrical::DCDCConverter>(1e-3),
      entry<rotational::Inertia>(0.05),
      entry<rotational::Fixed>(),
      entry<rotational::TorqueSource>(),
      entry<rotational::Damper>(0.01),
      entry<rotational::DCMotor>(0.0153, 0.0153, 0.82, 0.98),
      entry<rotational::DCMotor>(0.0153, 0.0153, 0.82, 0.98, 1e-3),
      entry<rotational::SpeedSensor>(),
      entry<electrical::VoltageSensor>(),
      entry<electrical::CurrentSensor>(),
      entry<control::Constant>(3.0),
      entry<control::Step>(2.0, 1.0, 0.5),
      entry<control::SampledPI>(0.5, 2.0, 0.1, -10.0, 10.0),
      entry<control::Gain>(2.5),
      entry<control::Sum>(std::vector<double>{1.0, -1.0, 0.5}),
      entry<control::Product>(),
      entry<control::Table>(std::vector<double>{0.0, 1.0, 3.0}, std::vector<double>{1.0, 2.0, -1.0}),
      entry<control::Saturation>(-1.0, 1.2),
      entry<control::RateLimiter>(2.0, 3.0),
      entry<control::Integrator>(1.5, 0.2),
      entry<control::FirstOrderLag>(2.0, 0.3),
      entry<control::PI>(0.5, 2.0, -5.0, 5.0),
      entry<control::ZeroOrderHold>(0.1),
      entry<control::GaussianNoise>(0.1, 0.1, 42u),
      entry<control::SignalRecorder>(0.1),
      entry<control::PiecewiseConstant>(std::vector<double>{0.0, 1.0}, std::vector<double>{2.0, 3.0}),
      entry<control::PiecewiseLinear>(std::vector<double>{0.0, 1.0}, std::vector<double>{2.0, 3.0}),
      entry<control::StaticFunction<decltype(smooth_square)>>(smooth_square),
      entry<CatalogEKF>(CatalogDecay{}, CatalogEKF::Filter::Options{0.1}, CatalogEKF::Vx(1.0), CatalogEKF::Mx(1.0),
                        CatalogEKF::Mx(0.01), CatalogEKF::My(0.1)),
      entry<CatalogLQR>(CatalogScalarPlant{}, Eigen::MatrixXd::Identity(1, 1), Eigen::MatrixXd::Identity(1, 1), 0.1,
                        std::vector<double>{-2.0}, std::vector<double>{2.0}),
      entry<battery::P2DCell>(),
      entry<battery::PackScaler>(28.0, 1.0),
      entry<battery::SpmCell<4>>(),
      entry<battery::SpmSoc<11>>(battery::SingleParticleModel<11>::from(battery::smith_cell())),
      entry<CatalogLQR>(CatalogScalarPlant{}, Eigen::MatrixXd::Identity(1, 1), Eigen::MatrixXd::Identity(1, 1), 0.0,
                        std::vector<double>{-2.0}, std::vector<double>{2.0}, 0.01, std::vector<double>{0.5}),
      entry<CatalogEKF>(CatalogDecay{}, CatalogEKF::Filter::Options{0.1}, CatalogEKF::Vx(1.0), CatalogEKF::Mx(1.0),
                        CatalogEKF::Mx(0.01), CatalogEKF::My(0.1), CatalogEKF::OutputHold::Ramp),
      entry<CatalogEKFSensitivity>(CatalogRateDecay{Dual<1>(1.0)}, control::EkfOptions{0.1}, Eigen::Matrix<double, 1, 1>(1.0),
                                   Eigen::Matrix<double, 1, 1>(1.0), Eigen::Matrix<double, 1, 1>(0.01),
                                   Eigen::Matrix<double, 1, 1>(0.1), CatalogFirstState{}),
      entry<fuelcell::AirFlowController>(),
      entry<electrical::Cycler>(-6.0, 4.0, electrical::CyclerAfterLimit::ConstantVoltage, 0.3),
      entry<gas::Ambient>(),
      entry<gas::HydrogenTank>(),
      entry<gas::IsothermalVolume>(),
      entry<gas::ManifoldVolume>(),
      entry<gas::MoistVolume>(),
      entry<gas::MoistVolume>(std::array<bool, 3>{false, false, true}),
      entry<gas::LinearOrifice>(),
      entry<gas::Nozzle>(),
      entry<gas::ProportionalValve>(),
      entry<gas::Cooler>(),
      entry<gas::Humidifier>(),
      entry<gas::Compressor>(),
      entry<gas::PressureSensor>(),
      entry<gas::MassFlowSensor>(),
      entry<fuelcell::Stack>(),
      entry<fuelcell::OxygenExcessRatio>(),
      entry<reference::Robertson>(),
      entry<reference::Heat2D>(6),
  };
  return catalog;
}

}  // namespace fchps
