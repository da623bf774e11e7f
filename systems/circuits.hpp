// Small circuits (circuits.cpp), also used by tests and benchmarks.
#pragma once

#include <memory>

#include "fchps/framework/model.hpp"

namespace fchps {

std::unique_ptr<Component> build_rc_charge();
std::unique_ptr<Component> build_rlc_step();
std::unique_ptr<Component> build_rc_sampled_pi();
std::unique_ptr<Component> build_supercap_bus();

}  // namespace fchps
