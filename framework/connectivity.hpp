// Connections checked before anything is flattened or solved: a physical
// port (electrical pin, flange, gas port) that nothing is connected to, a
// signal input that no output drives, two outputs driving one signal, an
// input declaring a unit driven by an output of another unit. Each
// problem names the port, so a schematic or a model file can say where.
// A port left open on purpose is declared so (Composite::leave_open): its
// flows are then zero, as an open circuit.
#pragma once

#include <string>
#include <vector>

#include "fchps/framework/model.hpp"

namespace fchps {

struct ConnectionProblem {
  const Port* port = nullptr;
  std::string message;  // "pin 'battery.n' (electrical) is connected to nothing ..."
};

std::vector<ConnectionProblem> connection_problems(const Component& root);

// Throws ModelError listing every problem (one per line).
void check_connections(const Component& root);

}  // namespace fchps
