#include "fchps/framework/connectivity.hpp"

#include <numeric>
#include <unordered_map>

namespace fchps {

namespace {

// The kind of a port for messages and checks.
bool is_signal(const Port& p) { return p.type().domain == "signal"; }
bool is_input(const Port& p) {
  return is_signal(p) && p.size() == 1 && p.type().vars[0].kind == PortVarKind::Input;
}
bool is_output(const Port& p) {
  return is_signal(p) && p.size() == 1 && p.type().vars[0].kind == PortVarKind::Output;
}

// The units a signal's ends declare ("" for an input: any unit).
std::string output_unit(const Port& p) {
  const auto* out = dynamic_cast<const RealOutput*>(&p);
  return out ? out->unit() : std::string();
}
std::string input_unit(const Port& p) {
  const auto* in = dynamic_cast<const RealInput*>(&p);
  return in ? in->unit() : std::string();
}
bool unit_mismatch(const Port& output, const Port& input) {
  const std::string expected = input_unit(input);
  return !expected.empty() && output_unit(output) != expected;
}

}  // namespace

std::vector<ConnectionProblem> connection_problems(const Component& root) {
  // Every port of an atomic component (composites only expose those).
  std::vector<const Port*> ports;
  std::unordered_map<const Port*, int> id;
  std::vector<std::pair<const Port*, const Port*>> links;
  std::vector<const Port*> open;
  root.visit([&](const Component& c) {
    if (dynamic_cast<const AtomicComponent*>(&c))
      for (const Port* p : c.ports()) {
        id[p] = static_cast<int>(ports.size());
        ports.push_back(p);
      }
    if (const auto* k = dynamic_cast<const Composite*>(&c)) {
      links.insert(links.end(), k->connections().begin(), k->connections().end());
      open.insert(open.end(), k->left_open().begin(), k->left_open().end());
    }
  });
  std::vector<int> parent(ports.size());
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](int a) {
    while (parent[a] != a) a = parent[a] = parent[parent[a]];
    return a;
  };
  for (const auto& [a, b] : links) {
    const auto ia = id.find(a), ib = id.find(b);
    if (ia != id.end() && ib != id.end()) parent[find(ia->second)] = find(ib->second);
  }
  std::vector<int> members(ports.size(), 0), outputs(ports.size(), 0);
  std::vector<const Port*> driver(ports.size(), nullptr);  // a set's output
  for (std::size_t k = 0; k < ports.size(); ++k) {
    const int s = find(static_cast<int>(k));
    ++members[s];
    if (is_output(*ports[k])) {
      ++outputs[s];
      driver[s] = ports[k];
    }
  }
  std::vector<char> is_open(ports.size(), 0);
  for (const Port* p : open)
    if (const auto it = id.find(p); it != id.end()) is_open[it->second] = 1;

  std::vector<ConnectionProblem> out;
  std::vector<char> reported(ports.size(), 0);
  for (std::size_t k = 0; k < ports.size(); ++k) {
    const Port& p = *ports[k];
    const int s = find(static_cast<int>(k));
    if (!is_signal(p) && members[s] == 1 && !is_open[k]) {
      out.push_back({&p, p.type().domain + " port '" + p.path() + "' of " + p.owner().type_name() +
                             " is connected to nothing (connect it, or declare it open)"});
    } else if (is_input(p) && outputs[s] == 0) {
      out.push_back({&p, "signal input '" + p.path() + "' of " + p.owner().type_name() + " is driven by no output"});
    } else if (is_input(p) && outputs[s] == 1 && unit_mismatch(*driver[s], p)) {
      out.push_back({&p, "signal '" + driver[s]->path() + "' [" + output_unit(*driver[s]) + "] drives '" + p.path() +
                             "' [" + input_unit(p) + "]: units differ"});
    } else if (is_output(p) && outputs[s] > 1 && !reported[s]) {
      reported[s] = 1;
      std::string names;
      for (std::size_t q = 0; q < ports.size(); ++q)
        if (find(static_cast<int>(q)) == s && is_output(*ports[q])) names += (names.empty() ? "'" : ", '") + ports[q]->path() + "'";
      out.push_back({&p, "signal outputs " + names + " are connected to each other; a signal has one driver"});
    }
  }
  return out;
}

void check_connections(const Component& root) {
  std::string message;
  for (const auto& problem : connection_problems(root)) message += (message.empty() ? "" : "\n") + problem.message;
  if (!message.empty()) throw ModelError(message);
}

}  // namespace fchps
