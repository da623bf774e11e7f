// The SUNDIALS verification problems as systems: robertson, heat2d.
#include <cmath>

#include "fchps/components/reference/heat2d.hpp"
#include "fchps/components/reference/robertson.hpp"
#include "fchps/framework/solver_settings.hpp"
#include "fchps/systems/library.hpp"

namespace fchps {

namespace {
struct NoSettings {};
struct Heat2DSettings {
  int m = 10;
};
}  // namespace

void register_reference_systems(SystemRegistry& registry) {
  registry.add("robertson", "Robertson kinetics DAE (SUNDIALS idaRoberts_klu)", Fields<NoSettings>(),
               [](const NoSettings&, const GivenValues&) {
                 SystemBuild b;
                 b.model = std::make_unique<reference::Robertson>("robertson");
                 b.options = solver_options(4e10, 0, 1e-4, 1e-6);
                 b.options.init = InitMode::Given;
                 b.options.stop_at_end = false;  // as idaRoberts_klu: step past the last output and interpolate
                 for (int k = 0; k < 12; ++k) b.options.output_times.push_back(0.4 * std::pow(10.0, k));
                 b.record = {"*"};
                 return b;
               });
  Fields<Heat2DSettings> heat;
  heat.integer("heat.m", &Heat2DSettings::m, 3, 2000, "grid points per side");
  registry.add("heat2d", "2-D heat equation DAE on an m x m grid (SUNDIALS idaHeat2D_klu; m = 10)", heat,
               [](const Heat2DSettings& c, const GivenValues&) {
                 SystemBuild b;
                 b.model = std::make_unique<reference::Heat2D>("heat", c.m);
                 b.options = solver_options(10.24, 0, 0.0, 1e-8);
                 b.options.output_times = {0.01, 0.02, 0.04, 0.08, 0.16, 0.32, 0.64, 1.28, 2.56, 5.12, 10.24};
                 b.record = {"*"};
                 return b;
               });
}

}  // namespace fchps
