// Every atomic component the library builds, for the generic tests (AD
// Jacobian against finite differences, traced pattern, hand-written
// Jacobians, naming): each registered type with its default arguments and
// with each of its examples (a composite type contributes the parts that no
// other type covers), plus test instantiations of the templated blocks whose
// models are compiled code (EKF, LQR, EKF sensitivity).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "fchps/framework/model.hpp"

namespace fchps::testing {

struct LibraryInstance {
  std::string label;                 // "electrical.Resistor", "rotational.DCMotor {L_a_H=1e-3}", ...
  std::shared_ptr<Component> owner;  // keeps the instance alive
  const AtomicComponent* atomic = nullptr;
};
std::vector<LibraryInstance> library_instances();

}  // namespace fchps::testing
