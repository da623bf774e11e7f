// Study instrumentation as add-ons: parts and figures that attach to any
// system having the parts they need, switched on by a flag setting
// (`--set addon.nominal_shadow=true`), instead of flags inside one builder.
//
//   nominal_shadow   Table 2: beside the loop's SOC filter (a
//                    battery.PaperSocObserver), a nominal twin on the same
//                    measurements, and eq. (27) int (soc_nom - soc_loop)^2 dt.
//   soc_sensitivity  Table 2 to first order: the nominal filter again on
//                    Dual<6>, d soc_hat / d ln p of its six parameters and
//                    int (d soc_hat / d ln p)^2 dt.
#pragma once

#include <vector>

#include "fchps/framework/registry.hpp"

namespace fchps {

// The add-ons' flags (addon.<name>), for listings.
std::vector<SettingSpec> addon_specs();

// Attaches every add-on whose flag is given true, in this file's order.
// SettingError when the system lacks the part an add-on needs.
void attach_addons(SystemBuild& build, const GivenValues& given);

}  // namespace fchps
