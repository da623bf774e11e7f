#include "components/catalog.hpp"

#include "components/control/sampled_pi.hpp"
#include "components/control/sources.hpp"
#include "components/electrical/basic.hpp"
#include "components/electrical/diode.hpp"
#include "components/electrical/sensors.hpp"
#include "components/electrical/sources.hpp"
#include "components/reference/heat2d.hpp"
#include "components/reference/robertson.hpp"

namespace fchps {

template <class T, class... Args>
static CatalogEntry entry(Args... args) {
  auto make = [=]() -> std::unique_ptr<AtomicComponent> { return std::make_unique<T>("x", args...); };
  return {make()->type_name(), make};
}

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
      entry<electrical::VoltageSensor>(),
      entry<electrical::CurrentSensor>(),
      entry<control::Constant>(3.0),
      entry<control::Step>(2.0, 1.0, 0.5),
      entry<control::SampledPI>(0.5, 2.0, 0.1, -10.0, 10.0),
      entry<reference::Robertson>(),
      entry<reference::Heat2D>(6),
  };
  return catalog;
}

}  // namespace fchps
