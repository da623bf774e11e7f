#include "fchps/framework/assembly.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "fchps/framework/connectivity.hpp"
#include "fchps/framework/structure.hpp"
#include "fchps/framework/text.hpp"

namespace fchps {

namespace {

std::string prefixed(const AtomicComponent& c, const std::string& local) {
  const std::string base = c.path();
  return base.empty() ? local : base + "." + local;
}

struct UnionFind {
  std::vector<int> parent;
  explicit UnionFind(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int find(int a) {
    while (parent[a] != a) a = parent[a] = parent[parent[a]];
    return a;
  }
  void unite(int a, int b) {
    a = find(a);
    b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
};

}  // namespace

// ---------------------------------------------------------------- flattening
Assembly::Assembly(const Component& root) {
  check_connections(root);
  flatten(root);
  collect_observables(root);
  build_pattern();
  check_structure();
}

Assembly Assembly::isolated(const AtomicComponent& component) {
  Assembly a;
  Leaf leaf;
  leaf.component = &component;
  for (const auto& decl : component.variables()) {
    leaf.global.push_back(a.size());
    a.unknowns_.push_back(Unknown{decl.name, {}, decl.options.unit, decl.options.nominal,
                                  decl.options.abs_tol, decl.options.sign, false});
  }
  for (const auto& eq : component.equation_names()) a.equations_.push_back(eq);
  for (const auto& [name, value] : component.discrete_states()) a.discrete_initial_.push_back(value);
  a.discrete_ = a.discrete_initial_;
  a.root_count_ = component.root_count();
  a.leaves_.push_back(std::move(leaf));
  a.flow_row0_ = a.equation_count();
  for (int k = 0; k < a.size(); ++k) a.by_name_[a.unknowns_[k].name] = k;
  a.build_pattern();
  return a;
}

// The working data of flattening: the atomic components in tree order,
// their ports numbered, the connections, and the connection sets over ports.
struct Assembly::Connections {
  std::vector<const AtomicComponent*> atoms;
  std::vector<std::pair<Port*, Port*>> links;
  std::unordered_map<const Port*, int> port_id;
  std::vector<const Port*> ports;
  UnionFind sets{0};
  std::vector<int64_t> flow_keys;  // (connection set, connector variable) of each flow row
  // Key of (connection set, variable k of the connector).
  int64_t key_of(const Port* p, int k) { return static_cast<int64_t>(sets.find(port_id.at(p))) * 1024 + k; }
  std::vector<std::string> members(int set) {
    std::vector<std::string> names;
    for (std::size_t q = 0; q < ports.size(); ++q)
      if (sets.find(static_cast<int>(q)) == set) names.push_back(ports[q]->path());
    return names;
  }
};

void Assembly::flatten(const Component& root) {
  Connections c = collect(root);
  merge_connection_sets(c);
  number_unknowns(c);
  name_flow_rows(c);
  check_references(c);
  alias_exposed_ports(root);
  index_names();
}

// The atomic components and every connection of the tree; each port numbered.
Assembly::Connections Assembly::collect(const Component& root) {
  Connections c;
  root.visit([&](const Component& node) {
    if (const auto* a = dynamic_cast<const AtomicComponent*>(&node)) c.atoms.push_back(a);
    if (const auto* k = dynamic_cast<const Composite*>(&node))
      c.links.insert(c.links.end(), k->connections().begin(), k->connections().end());
  });
  if (c.atoms.empty()) throw ModelError("model '" + root.name() + "' contains no component with equations");
  for (const auto* a : c.atoms)
    for (const Port* p : a->ports()) {
      c.port_id[p] = static_cast<int>(c.ports.size());
      c.ports.push_back(p);
    }
  return c;
}

// Connection sets over ports: connected ports are one set (union-find).
void Assembly::merge_connection_sets(Connections& c) {
  c.sets = UnionFind(c.ports.size());
  for (const auto& [a, b] : c.links) c.sets.unite(c.port_id.at(a), c.port_id.at(b));
}

// Global unknowns and row blocks, one component after the other: internal
// variables, outputs and port flows are the component's own; across
// variables of a connection set merge into one unknown; each through
// variable joins its set's flow row; inputs become aliases of the output
// that drives their set. Checks each component's balance.
void Assembly::number_unknowns(Connections& c) {
  std::unordered_map<int64_t, int> across, signal;
  std::unordered_map<int64_t, int> flow_row;
  struct PendingInput { std::size_t leaf; int local; int64_t key; std::string name; };
  std::vector<PendingInput> inputs;
  auto new_unknown = [&](const std::string& name, const VarOptions& o) {
    unknowns_.push_back(Unknown{name, {}, o.unit, o.nominal, o.abs_tol, o.sign, false, o.min, o.max});
    return static_cast<int>(unknowns_.size() - 1);
  };

  int32_t row = 0, disc = 0, roots = 0;
  for (const auto* a : c.atoms) {
    Leaf leaf;
    leaf.component = a;
    leaf.row0 = row;
    leaf.discrete0 = disc;
    leaf.root0 = roots;
    const auto& vars = a->variables();
    leaf.global.assign(vars.size(), -1);
    int own = 0;
    for (std::size_t j = 0; j < vars.size(); ++j) {
      const VarDecl& d = vars[j];
      const std::string full = prefixed(*a, d.name);
      const Port* port = d.port >= 0 ? a->ports()[d.port] : nullptr;
      const int k = port ? static_cast<int>(j) - port->var(0).index : 0;
      switch (d.role) {
        case Role::Internal:
          leaf.global[j] = new_unknown(full, d.options);
          ++own;
          break;
        case Role::Output: {
          leaf.global[j] = new_unknown(full, d.options);
          ++own;
          const int64_t key = c.key_of(port, k);
          if (signal.count(key))
            throw ModelError("signal outputs '" + unknowns_[signal[key]].name + "' and '" + full +
                             "' are connected to each other; an input can have one driver only");
          signal[key] = leaf.global[j];
          break;
        }
        case Role::Across: {
          const int64_t key = c.key_of(port, k);
          auto it = across.find(key);
          if (it == across.end()) {
            leaf.global[j] = across[key] = new_unknown(full, d.options);
          } else {
            leaf.global[j] = it->second;
            unknowns_[it->second].aliases.push_back(full);
          }
          break;
        }
        case Role::Through: {
          leaf.global[j] = new_unknown(full, d.options);
          ++own;
          const int64_t key = c.key_of(port, k);
          if (!flow_row.count(key)) {
            flow_row[key] = static_cast<int>(c.flow_keys.size());
            c.flow_keys.push_back(key);
            flow_sets_.emplace_back();
          }
          flow_sets_[flow_row[key]].push_back(leaf.global[j]);
          break;
        }
        case Role::Input:
          inputs.push_back({leaves_.size(), static_cast<int>(j), c.key_of(port, k), full});
          break;
      }
    }
    if (a->equation_count() != own) {
      int internal = 0, through = 0, outputs = 0;
      for (const auto& d : vars) {
        internal += d.role == Role::Internal;
        through += d.role == Role::Through;
        outputs += d.role == Role::Output;
      }
      throw ModelError("component '" + a->path() + "' (" + a->type_name() + ") has " +
                       std::to_string(a->equation_count()) + " equations for " + std::to_string(own) +
                       " unknowns of its own (" + std::to_string(internal) + " internal, " +
                       std::to_string(through) + " port flows, " + std::to_string(outputs) +
                       " outputs): each component must determine its internal variables, its "
                       "port flows and its outputs");
    }
    for (const auto& eq : a->equation_names()) equations_.push_back(prefixed(*a, eq));
    row += a->equation_count();
    for (const auto& [name, value] : a->discrete_states()) discrete_initial_.push_back(value);
    disc += static_cast<int32_t>(a->discrete_states().size());
    roots += a->root_count();
    leaves_.push_back(std::move(leaf));
  }
  root_count_ = roots;
  discrete_ = discrete_initial_;
  flow_row0_ = row;

  for (const auto& in : inputs) {
    auto it = signal.find(in.key);
    if (it == signal.end())
      throw ModelError("input '" + in.name + "' is not connected to any signal output");
    leaves_[in.leaf].global[in.local] = it->second;
    unknowns_[it->second].aliases.push_back(in.name);
  }
}

// One row per connection set and through variable, after the components'
// blocks: flows sum to zero. Its name lists the flows (or the lone port).
void Assembly::name_flow_rows(Connections& c) {
  for (std::size_t f = 0; f < c.flow_keys.size(); ++f) {
    const int set = static_cast<int>(c.flow_keys[f] / 1024);
    const auto members = c.members(set);
    std::string name;
    if (members.size() == 1) {
      name = unknowns_[flow_sets_[f][0]].name + " = 0 (port " + members[0] + " unconnected)";
    } else {
      std::vector<std::string> terms;
      for (int col : flow_sets_[f]) terms.push_back(unknowns_[col].name);
      name = "flow balance {" + join_names(terms) + "} (sum = 0)";
    }
    equations_.push_back(name);
  }
}

// Networks of potentials defined only up to a constant need a reference:
// connection sets joined through the ports of one component (of one
// domain) form a network, and some port of it must be a reference.
void Assembly::check_references(Connections& c) const {
  const auto& ports = c.ports;
  UnionFind nets(ports.size());
  for (std::size_t q = 0; q < ports.size(); ++q) nets.unite(static_cast<int>(q), c.sets.find(static_cast<int>(q)));
  for (const auto* a : c.atoms) {
    int first = -1;
    for (const Port* p : a->ports()) {
      if (!p->type().needs_reference) continue;
      if (first < 0) first = c.port_id.at(p);
      else if (ports[first]->type().domain == p->type().domain) nets.unite(first, c.port_id.at(p));
    }
  }
  std::unordered_map<int, bool> referenced;
  for (std::size_t q = 0; q < ports.size(); ++q) {
    if (!ports[q]->type().needs_reference) continue;
    bool& r = referenced[nets.find(static_cast<int>(q))];
    r = r || ports[q]->is_reference();
  }
  for (const auto& [net, has_reference] : referenced) {
    if (has_reference) continue;
    std::vector<std::string> names;
    const PortType* type = nullptr;
    for (std::size_t q = 0; q < ports.size(); ++q)
      if (nets.find(static_cast<int>(q)) == net) {
        names.push_back(ports[q]->path());
        type = &ports[q]->type();
      }
    throw ModelError(type->domain + " network {" + join_names(names) + "} has no reference potential (" +
                     type->unreferenced_hint + ")");
  }
}

// Exposed ports are reachable by their outer names too: "fc.lambda_O2"
// for a signal, "fc.p.v" / "fc.p.i" for a pin.
void Assembly::alias_exposed_ports(const Component& root) {
  std::unordered_map<const Component*, std::size_t> leaf_of;
  for (std::size_t li = 0; li < leaves_.size(); ++li) leaf_of[leaves_[li].component] = li;
  root.visit([&](const Component& c) {
    const auto* composite = dynamic_cast<const Composite*>(&c);
    if (!composite) return;
    const std::string base = composite->path();
    for (const auto& [outer, port] : composite->exposed()) {
      auto it = leaf_of.find(&port->owner());
      if (it == leaf_of.end()) continue;
      const std::string stem = base.empty() ? outer : base + "." + outer;
      const bool signal = port->type().domain == "signal";
      for (int k = 0; k < port->size(); ++k) {
        const int g = leaves_[it->second].global[port->var(k).index];
        unknowns_[g].aliases.push_back(signal ? stem : stem + "." + port->type().vars[k].name);
      }
    }
  });
}

void Assembly::index_names() {
  for (int k = 0; k < size(); ++k) {
    by_name_[unknowns_[k].name] = k;
    for (const auto& alias : unknowns_[k].aliases) by_name_[alias] = k;
  }
}

// ---------------------------------------------------------------- observables
void Assembly::collect_observables(const Component& root) {
  for (std::size_t li = 0; li < leaves_.size(); ++li)
    for (const Observable& o : leaves_[li].component->observables())
      observables_.push_back({prefixed(*leaves_[li].component, o.name), &o, static_cast<int32_t>(li)});
  // Composite aliases, outermost last so that an alias may name an inner alias.
  std::vector<const Composite*> composites;
  root.visit([&](const Component& c) {
    if (const auto* k = dynamic_cast<const Composite*>(&c)) composites.push_back(k);
  });
  for (auto it = composites.rbegin(); it != composites.rend(); ++it) {
    const std::string base = (*it)->path();
    auto full = [&](const std::string& local) { return base.empty() ? local : base + "." + local; };
    for (const auto& [name, inner] : (*it)->aliases()) {
      const std::string alias = full(name), target = full(inner);
      if (find(alias) >= 0 || find_observable(alias) >= 0)
        throw ModelError("alias '" + alias + "' repeats the name of a variable or observable");
      if (const int k = find(target); k >= 0) {
        unknowns_[k].aliases.push_back(alias);
        by_name_[alias] = k;
      } else if (const int o = find_observable(target); o >= 0) {
        observables_.push_back({alias, observables_[o].observable, observables_[o].leaf});
      } else {
        throw ModelError("alias '" + alias + "' of '" + (*it)->path() + "' names no variable or observable '" +
                         target + "'");
      }
    }
  }
}

int Assembly::find_observable(const std::string& name) const {
  for (std::size_t k = 0; k < observables_.size(); ++k)
    if (observables_[k].name == name) return static_cast<int>(k);
  return -1;
}

double Assembly::observable_value(int k, const double* y) const {
  const ObservableRef& o = observables_[k];
  const Leaf& L = leaves_[o.leaf];
  return o.observable->value(Reading(y, L.global.data(), discrete_.data() + L.discrete0));
}

int Assembly::find_discrete(const std::string& path) const {
  const auto dot = path.rfind('.');
  const std::string owner = dot == std::string::npos ? "" : path.substr(0, dot);
  const std::string name = dot == std::string::npos ? path : path.substr(dot + 1);
  for (const Leaf& L : leaves_) {
    if (L.component->path() != owner) continue;
    const auto& states = L.component->discrete_states();
    for (std::size_t k = 0; k < states.size(); ++k)
      if (states[k].first == name) return L.discrete0 + static_cast<int>(k);
  }
  return -1;
}

// ---------------------------------------------------------------- pattern
// What tracing found, for the colouring and the hot path's set-up.
struct Assembly::Traced {
  std::vector<double> y, yp;  // the start values traced at
  std::vector<std::vector<std::pair<int32_t, int32_t>>> local_nz;  // per leaf: (row, index in cols)
  std::vector<std::vector<std::pair<int32_t, int32_t>>> var_nz;    // per leaf: (row, local var)
  std::vector<std::vector<std::pair<int32_t, int32_t>>> mass_nz;   // per leaf: (row, index in cols) of y' only
  std::size_t max_local = 0, max_rows = 0;
};

void Assembly::build_pattern() {
  Traced traced = trace_patterns();
  color_components(traced);
  prepare_hot_path(traced);
}

// Each component traced once on Tracer at its start values: its incidence on
// y and y', which unknowns are differential, and the global CSC pattern.
Assembly::Traced Assembly::trace_patterns() {
  const int n = size();
  const int rows = equation_count();
  Traced t;
  t.y.resize(n);
  t.yp.resize(n);
  start_values(t.y.data(), t.yp.data());
  const std::vector<double>& y = t.y;
  const std::vector<double>& yp = t.yp;

  std::vector<std::pair<int64_t, int64_t>> entries;  // (col, row)
  t.local_nz.resize(leaves_.size());
  t.var_nz.resize(leaves_.size());
  t.mass_nz.resize(leaves_.size());
  for (std::size_t li = 0; li < leaves_.size(); ++li) {
    Leaf& L = leaves_[li];
    const AtomicComponent& c = *L.component;
    const int nl = c.variable_count();
    const int nr = c.equation_count();
    t.max_local = std::max<std::size_t>(t.max_local, nl);
    t.max_rows = std::max<std::size_t>(t.max_rows, nr);
    // Distinct global columns of this component.
    L.cols = L.global;
    std::sort(L.cols.begin(), L.cols.end());
    L.cols.erase(std::unique(L.cols.begin(), L.cols.end()), L.cols.end());
    L.local_col.resize(nl);
    for (int j = 0; j < nl; ++j)
      L.local_col[j] = static_cast<int32_t>(std::lower_bound(L.cols.begin(), L.cols.end(), L.global[j]) - L.cols.begin());

    std::vector<Tracer> x(nl), xp(nl), r(nr);
    for (int j = 0; j < nl; ++j) {
      x[j] = Tracer(y[L.global[j]]);
      x[j].deps = {j};
      xp[j] = Tracer(yp[L.global[j]]);
      xp[j].deps = {nl + j};
    }
    Local<Tracer> e(Tracer(0.0), x.data(), xp.data(), r.data(), discrete_.data() + L.discrete0);
    c.residual(e);
    for (int i = 0; i < nr; ++i) {
      if (r[i].deps.empty())
        throw ModelError("equation '" + equations_[L.row0 + i] + "' of " + c.type_name() +
                         " depends on no unknown (is it assigned in the residual?)");
      for (int32_t dep : r[i].deps) {
        const bool is_derivative = dep >= nl;
        const int j = is_derivative ? dep - nl : dep;
        const int g = L.global[j];
        if (is_derivative) {
          unknowns_[g].differential = true;
          t.mass_nz[li].emplace_back(i, L.local_col[j]);
        }
        entries.emplace_back(g, L.row0 + i);
        t.local_nz[li].emplace_back(i, L.local_col[j]);
        t.var_nz[li].emplace_back(i, j);
      }
    }
  }
  for (std::size_t f = 0; f < flow_sets_.size(); ++f)
    for (int col : flow_sets_[f]) entries.emplace_back(col, flow_row0_ + static_cast<int64_t>(f));
  std::sort(entries.begin(), entries.end());
  entries.erase(std::unique(entries.begin(), entries.end()), entries.end());
  incidence_.rows = rows;
  incidence_.cols = n;
  incidence_.colptr.assign(n + 1, 0);
  incidence_.rowind.clear();
  incidence_.rowind.reserve(entries.size());
  for (const auto& [col, row] : entries) {
    ++incidence_.colptr[col + 1];
    incidence_.rowind.push_back(row);
  }
  for (int k = 0; k < n; ++k) incidence_.colptr[k + 1] += incidence_.colptr[k];
  // KLU factors the incidence and nothing more: every entry any seeds can
  // fill is in it (cj only scales dF/dy' entries; IDA adds nothing to a user
  // Jacobian). Entries that are always zero cost KLU dearly: with the full
  // diagonal that used to be added here, BTF's maximum transversal returned
  // the identity, so nearly every diagonal pivot was an exact zero (sim1: 732
  // of 737), partial pivoting left the fill-reducing order (L+U 52 000
  // instead of 3 600) and BTF found 6 diagonal blocks instead of 185.
  pattern_ = incidence_;
  return t;
}

namespace {
// Sorted and without repeats.
void make_unique(std::vector<std::pair<int32_t, int32_t>>& nz) {
  std::sort(nz.begin(), nz.end());
  nz.erase(std::unique(nz.begin(), nz.end()), nz.end());
}

// A component's non-zeros nz (row, index in cols) coloured over its local
// rows, and grouped by sweep with the seeds of the columns `seeded` marks.
Assembly::Leaf::Sweeps coloured_sweeps(const Assembly::Leaf& L, const std::vector<std::pair<int32_t, int32_t>>& nz,
                                       const std::vector<char>& seeded, const SparsityPattern& pattern) {
  const std::size_t nc = L.cols.size();
  std::vector<std::vector<int32_t>> rows_of(nc);
  for (const auto& [i, c] : nz) rows_of[c].push_back(i);
  Assembly::Leaf::Sweeps out;
  const std::vector<int32_t> color = greedy_column_coloring(L.component->equation_count(), rows_of, &out.colors);
  if (nz.empty()) out.colors = 0;
  const int sweeps = (out.colors + kLanes - 1) / kLanes;
  std::vector<std::pair<int32_t, Assembly::Leaf::Entry>> by_sweep;
  for (const auto& [i, c] : nz)
    by_sweep.push_back({color[c] / kLanes, {i, color[c] % kLanes, pattern.slot(L.row0 + i, L.cols[c])}});
  std::vector<int32_t> order(by_sweep.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int32_t p, int32_t q) { return by_sweep[p].first < by_sweep[q].first; });
  out.entry_begin.assign(sweeps + 1, 0);
  for (int32_t k : order) {
    out.entries.push_back(by_sweep[k].second);
    out.entry_col.push_back(L.cols[nz[k].second]);
    ++out.entry_begin[by_sweep[k].first + 1];
  }
  for (int s = 0; s < sweeps; ++s) out.entry_begin[s + 1] += out.entry_begin[s];
  out.seed_begin.assign(sweeps + 1, 0);
  for (int s = 0; s < sweeps; ++s) {
    for (std::size_t j = 0; j < L.global.size(); ++j) {
      const int32_t c = L.local_col[j];
      if (seeded[c] && color[c] / kLanes == s) out.seeds.push_back({static_cast<int32_t>(j), color[c] % kLanes});
    }
    out.seed_begin[s + 1] = static_cast<int32_t>(out.seeds.size());
  }
  return out;
}
}  // namespace

// Per-component colouring of the distinct global columns (over the local
// rows), the sweeps of 8 colours, and the CSC slot of every local non-zero;
// the same over the y' dependences alone for the mass matrix.
void Assembly::color_components(Traced& t) {
  for (std::size_t li = 0; li < leaves_.size(); ++li) {
    Leaf& L = leaves_[li];
    auto& nz = t.local_nz[li];
    make_unique(nz);
    const std::size_t nc = L.cols.size();
    std::vector<std::pair<int32_t, int32_t>> varying, constant;
    for (const auto& e : nz) (L.component->constant_jacobian_row(e.first) ? constant : varying).push_back(e);
    L.jacobian_sweeps = coloured_sweeps(L, varying, std::vector<char>(nc, 1), pattern_);
    L.constant_sweeps = coloured_sweeps(L, constant, std::vector<char>(nc, 1), pattern_);
    auto& mz = t.mass_nz[li];
    make_unique(mz);
    std::vector<char> has_derivative(nc, 0);
    for (const auto& [i, c] : mz) has_derivative[c] = 1;
    L.mass_sweeps = coloured_sweeps(L, mz, has_derivative, pattern_);
    L.reads_derivatives = !mz.empty();
    if (L.component->constant_mass()) L.mass_values.reserve(L.mass_sweeps.entries.size());  // filled at the first evaluation
    L.constant_dy.reserve(L.constant_sweeps.entries.size());  // filled at a run's first Jacobian
    L.constant_dyp.reserve(L.constant_sweeps.entries.size());

    auto& vz = t.var_nz[li];
    make_unique(vz);
    L.row_begin.assign(L.component->equation_count() + 1, 0);
    L.row_entries.clear();
    for (const auto& [i, j] : vz) {
      ++L.row_begin[i + 1];
      L.row_entries.emplace_back(j, pattern_.slot(L.row0 + i, L.global[j]));
    }
    for (int i = 0; i < L.component->equation_count(); ++i) L.row_begin[i + 1] += L.row_begin[i];
  }
  flow_slots_.assign(flow_sets_.size(), {});
  for (std::size_t f = 0; f < flow_sets_.size(); ++f)
    for (int col : flow_sets_[f]) flow_slots_[f].push_back(pattern_.slot(flow_row0_ + static_cast<int64_t>(f), col));
}

// Scratch of the hot path, sized once, and which components write their own
// Jacobian: asked once here, so the hot path does not gather values for
// components that then decline.
void Assembly::prepare_hot_path(const Traced& t) {
  const int n = size();
  const int rows = equation_count();
  xd_.assign(t.max_local, 0.0);
  xpd_.assign(t.max_local, 0.0);
  xj_.assign(t.max_local, Jet());
  xpj_.assign(t.max_local, Jet());
  rj_.assign(t.max_rows, Jet());
  fd_y_.assign(n, 0.0);
  fd_yp_.assign(n, 0.0);
  fd_r1_.assign(rows, 0.0);
  fd_r2_.assign(rows, 0.0);
  zeros_.assign(std::max<std::size_t>(n, t.max_local), 0.0);  // also the y' of a residual that reads none
  ones_.assign(n, 1.0);
  for (Leaf& L : leaves_) {
    bool consecutive = !L.global.empty();
    for (std::size_t j = 1; j < L.global.size() && consecutive; ++j) consecutive = L.global[j] == L.global[0] + int32_t(j);
    L.contiguous_from = consecutive ? L.global[0] : -1;
  }
  std::vector<double> scratch(pattern_.nnz());
  for (Leaf& L : leaves_)
    L.hand_jacobian = hand_jacobian(L, 0.0, t.y.data(), t.yp.data(), ones_.data(), ones_.data(), scratch.data());
}

void Assembly::color_columns() const {
  std::vector<std::vector<int32_t>> rows_of(size());
  for (int c = 0; c < size(); ++c)
    for (int64_t k = pattern_.colptr[c]; k < pattern_.colptr[c + 1]; ++k)
      rows_of[c].push_back(static_cast<int32_t>(pattern_.rowind[k]));
  fd_color_ = greedy_column_coloring(equation_count(), rows_of, &fd_colors_);
  fd_colored_ = true;
}

void Assembly::check_structure() const {
  if (equation_count() != size())
    throw ModelError("the model has " + std::to_string(equation_count()) + " equations for " +
                     std::to_string(size()) + " unknowns");
  const auto diagnosis = diagnose_structure(incidence_);
  if (diagnosis.ok) return;
  std::vector<std::string> vars, eqs;
  for (int v : diagnosis.free_variables) vars.push_back(unknowns_[v].name);
  for (int e : diagnosis.redundant_equations) eqs.push_back("'" + equations_[e] + "'");
  std::string msg = "the model is structurally singular:";
  if (!vars.empty())
    msg += " variable" + std::string(vars.size() > 1 ? "s " : " ") + join_names(vars) +
           (vars.size() > 1 ? " are" : " is") + " not determined by any equation;";
  if (!eqs.empty()) msg += " equations " + join_names(eqs) + " over-determine the variables they contain";
  throw ModelError(msg);
}

// ---------------------------------------------------------------- queries
int Assembly::differential_count() const {
  return static_cast<int>(std::count_if(unknowns_.begin(), unknowns_.end(), [](const Unknown& u) { return u.differential; }));
}

int Assembly::max_colors() const {
  int m = 0;
  for (const auto& L : leaves_) m = std::max(m, L.jacobian_sweeps.colors);
  return m;
}

int Assembly::total_sweeps() const {
  int s = 0;
  for (const auto& L : leaves_) s += L.jacobian_sweeps.count();
  return s;
}

int Assembly::find(const std::string& name) const {
  auto it = by_name_.find(name);
  return it == by_name_.end() ? -1 : it->second;
}

std::vector<std::string> Assembly::all_names() const {
  std::vector<std::string> out;
  for (const auto& u : unknowns_) {
    out.push_back(u.name);
    out.insert(out.end(), u.aliases.begin(), u.aliases.end());
  }
  return out;
}

void Assembly::reset_discrete(double t0) {
  discrete_ = discrete_initial_;
  for (const Leaf& L : leaves_) L.component->reset(t0, discrete_.data() + L.discrete0);
}

void Assembly::start_values(double* y, double* yp) const {
  std::fill(y, y + size(), 0.0);
  std::fill(yp, yp + size(), 0.0);
  for (const Leaf& L : leaves_) {
    const auto& vars = L.component->variables();
    for (std::size_t j = 0; j < vars.size(); ++j) {
      const auto& o = vars[j].options;
      const bool owned = vars[j].role != Role::Across && vars[j].role != Role::Input;
      if (owned || o.start != 0.0) y[L.global[j]] = o.start;
      if (owned || o.start_der != 0.0) yp[L.global[j]] = o.start_der;
    }
  }
  std::vector<double> x, xp;
  for (const Leaf& L : leaves_) {
    const std::size_t nl = L.global.size();
    x.resize(nl);
    xp.resize(nl);
    for (std::size_t j = 0; j < nl; ++j) {
      x[j] = y[L.global[j]];
      xp[j] = yp[L.global[j]];
    }
    L.component->start(x.data(), xp.data());
    for (std::size_t j = 0; j < nl; ++j) {
      y[L.global[j]] = x[j];
      yp[L.global[j]] = xp[j];
    }
  }
}

// ---------------------------------------------------------------- hot path
// A component's local y and y': in place when its unknowns are consecutive,
// else gathered from the global vectors into the scratch.
std::pair<const double*, const double*> Assembly::gather(const Leaf& L, const double* y, const double* yp,
                                                         bool with_derivatives) const {
  if (L.contiguous_from >= 0) return {y + L.contiguous_from, yp + L.contiguous_from};
  const std::size_t nl = L.global.size();
  for (std::size_t j = 0; j < nl; ++j) xd_[j] = y[L.global[j]];
  if (!with_derivatives) return {xd_.data(), zeros_.data()};
  for (std::size_t j = 0; j < nl; ++j) xpd_[j] = yp[L.global[j]];
  return {xd_.data(), xpd_.data()};
}

void Assembly::leaf_residual(const Leaf& L, double t, const double* y, const double* yp, const double* discrete,
                             double* rows) const {
  std::fill(rows, rows + L.component->equation_count(), 0.0);
  evaluate_zeroed(L, t, y, yp, discrete, rows);
}

// Rows already zeroed: components may add into them.
void Assembly::evaluate_zeroed(const Leaf& L, double t, const double* y, const double* yp, const double* discrete,
                               double* rows) const {
  const auto [x, xp] = gather(L, y, yp, L.reads_derivatives);
  Local<double> e(t, x, xp, rows, discrete + L.discrete0);
  L.component->residual(e);
}

void Assembly::residual(double t, const double* y, const double* yp, double* r) const {
  // The leaves' rows are consecutive from 0: one fill for all of them, not a
  // library call per leaf (most leaves have one to three rows).
  std::fill(r, r + flow_row0_, 0.0);
  for (const Leaf& L : leaves_) evaluate_zeroed(L, t, y, yp, discrete_.data(), r + L.row0);
  for (std::size_t f = 0; f < flow_sets_.size(); ++f) {
    double sum = 0.0;
    for (int col : flow_sets_[f]) sum += y[col];
    r[flow_row0_ + f] = sum;
  }
}

// One component's AD sweeps: the values once; each sweep seeds its
// variables' lanes (y_j with a_j, y'_j with b_j), evaluates, scatters its
// entries into their CSC slots and clears its seeds again.
void Assembly::ad_sweeps(const Leaf& L, const Leaf::Sweeps& sweeps, double t, const double* y, const double* yp,
                         const double* a, const double* b, double* values) const {
  const int nr = L.component->equation_count();
  for (std::size_t j = 0; j < L.global.size(); ++j) {
    xj_[j] = Jet(y[L.global[j]]);
    xpj_[j] = Jet(yp[L.global[j]]);
  }
  for (int s = 0; s < sweeps.count(); ++s) {
    const Leaf::Seed* first = sweeps.seeds.data() + sweeps.seed_begin[s];
    const Leaf::Seed* last = sweeps.seeds.data() + sweeps.seed_begin[s + 1];
    for (const Leaf::Seed* sd = first; sd != last; ++sd) {
      xj_[sd->var].d[sd->lane] = a[L.global[sd->var]];
      xpj_[sd->var].d[sd->lane] = b[L.global[sd->var]];
    }
    std::fill(rj_.begin(), rj_.begin() + nr, Jet());
    Local<Jet> e(Jet(t), xj_.data(), xpj_.data(), rj_.data(), discrete_.data() + L.discrete0);
    // The Jacobian's own sweeps read no constant_jacobian row (constant_rows writes those).
    e.want_constant_rows(&sweeps != &L.jacobian_sweeps || L.constant_sweeps.entries.empty());
    L.component->residual(e);
    for (int32_t k = sweeps.entry_begin[s]; k < sweeps.entry_begin[s + 1]; ++k) {
      const Leaf::Entry& en = sweeps.entries[k];
      values[en.slot] = rj_[en.row].d[en.lane];
    }
    for (const Leaf::Seed* sd = first; sd != last; ++sd) xj_[sd->var].d[sd->lane] = xpj_[sd->var].d[sd->lane] = 0.0;
  }
}

void Assembly::jacobian(double t, const double* y, const double* yp, const double* a, const double* b,
                        double* values) const {
  std::fill(values, values + pattern_.nnz(), 0.0);
  for (const Leaf& L : leaves_) {
    if (use_hand_jacobians_ && L.hand_jacobian) hand_jacobian(L, t, y, yp, a, b, values);
    else {
      ad_sweeps(L, L.jacobian_sweeps, t, y, yp, a, b, values);
      if (!L.constant_sweeps.entries.empty()) constant_rows(L, t, y, yp, a, b, values);
    }
  }
  for (std::size_t f = 0; f < flow_sets_.size(); ++f)
    for (std::size_t k = 0; k < flow_sets_[f].size(); ++k) values[flow_slots_[f][k]] = a[flow_sets_[f][k]];
}

// The constant_jacobian rows: dF/dy and dF/dy' by two AD passes at the
// first Jacobian of a run, then a dF/dy + b dF/dy' per entry.
void Assembly::constant_rows(const Leaf& L, double t, const double* y, const double* yp, const double* a,
                             const double* b, double* values) const {
  const auto& entries = L.constant_sweeps.entries;
  if (L.constant_dy.empty() || !keep_constant_rows_) {
    L.constant_dy.resize(entries.size());
    L.constant_dyp.resize(entries.size());
    ad_sweeps(L, L.constant_sweeps, t, y, yp, ones_.data(), zeros_.data(), values);
    for (std::size_t k = 0; k < entries.size(); ++k) L.constant_dy[k] = values[entries[k].slot];
    ad_sweeps(L, L.constant_sweeps, t, y, yp, zeros_.data(), ones_.data(), values);
    for (std::size_t k = 0; k < entries.size(); ++k) L.constant_dyp[k] = values[entries[k].slot];
  }
  const int32_t* col = L.constant_sweeps.entry_col.data();
  for (std::size_t k = 0; k < entries.size(); ++k)
    values[entries[k].slot] = a[col[k]] * L.constant_dy[k] + b[col[k]] * L.constant_dyp[k];
}

void Assembly::forget_constant_parts() const {
  for (const Leaf& L : leaves_) {
    L.mass_values.clear();
    L.constant_dy.clear();
    L.constant_dyp.clear();
  }
}

void Assembly::mass_matrix(double t, const double* y, const double* yp, double* values) const {
  std::fill(values, values + pattern_.nnz(), 0.0);
  for (const Leaf& L : leaves_) {
    const auto& entries = L.mass_sweeps.entries;
    if (use_hand_jacobians_ && L.hand_jacobian) {
      hand_jacobian(L, t, y, yp, zeros_.data(), ones_.data(), values);
    } else if (!L.mass_values.empty()) {  // a constant mass part, evaluated before
      for (std::size_t k = 0; k < entries.size(); ++k) values[entries[k].slot] = L.mass_values[k];
    } else if (L.mass_sweeps.count() > 0) {
      ad_sweeps(L, L.mass_sweeps, t, y, yp, zeros_.data(), ones_.data(), values);
      if (L.component->constant_mass())
        for (const auto& en : entries) L.mass_values.push_back(values[en.slot]);
    }
  }
}

bool Assembly::hand_jacobian(const Leaf& L, double t, const double* y, const double* yp, const double* a,
                             const double* b, double* values) const {
  const auto [x, xp] = gather(L, y, yp);
  const Local<double> e(t, x, xp, nullptr, discrete_.data() + L.discrete0);
  JacobianWriter writer;
  writer.global_ = L.global.data();
  writer.a_ = a;
  writer.b_ = b;
  writer.values_ = values;
  writer.row_begin_ = L.row_begin.data();
  writer.entries_ = L.row_entries.data();
  writer.component_ = L.component;
  return L.component->jacobian(e, writer);
}

void Assembly::jacobian_fd(double t, const double* y, const double* yp, const double* a, const double* b,
                           double* values, bool central) const {
  const int n = size();
  const double eps = std::numeric_limits<double>::epsilon();
  const double rel = central ? std::cbrt(eps) : std::sqrt(eps);
  if (!fd_colored_) color_columns();
  std::fill(values, values + pattern_.nnz(), 0.0);
  if (!central) residual(t, y, yp, fd_r1_.data());
  for (int color = 0; color < fd_colors_; ++color) {
    std::copy(y, y + n, fd_y_.begin());
    std::copy(yp, yp + n, fd_yp_.begin());
    auto step = [&](int j) { return rel * std::max({std::abs(y[j]), unknowns_[j].nominal, 1e-8}); };
    for (int j = 0; j < n; ++j)
      if (fd_color_[j] == color) {
        fd_y_[j] += a[j] * step(j);
        fd_yp_[j] += b[j] * step(j);
      }
    residual(t, fd_y_.data(), fd_yp_.data(), fd_r2_.data());
    if (central) {
      for (int j = 0; j < n; ++j)
        if (fd_color_[j] == color) {
          fd_y_[j] = y[j] - a[j] * step(j);
          fd_yp_[j] = yp[j] - b[j] * step(j);
        }
      residual(t, fd_y_.data(), fd_yp_.data(), fd_r1_.data());
    }
    for (int j = 0; j < n; ++j) {
      if (fd_color_[j] != color) continue;
      const double denom = (central ? 2.0 : 1.0) * step(j);
      for (int64_t k = pattern_.colptr[j]; k < pattern_.colptr[j + 1]; ++k) {
        const int64_t row = pattern_.rowind[k];
        values[k] = (fd_r2_[row] - fd_r1_[row]) / denom;
      }
    }
  }
}

void Assembly::check_output(const Leaf& L, double t, const double* y, const double* yp, OutputWarnings& w) const {
  const auto [x, xp] = gather(L, y, yp);
  const Local<double> e(t, x, xp, nullptr, discrete_.data() + L.discrete0);
  L.component->check_output(e, w);
}

void Assembly::leaf_roots(const Leaf& L, double t, const double* y, const double* yp, const double* discrete,
                          double* g) const {
  if (L.component->root_count() == 0) return;
  const auto [x, xp] = gather(L, y, yp);
  const Local<double> e(t, x, xp, nullptr, discrete + L.discrete0);
  L.component->roots(e, g);
}

void Assembly::roots(double t, const double* y, const double* yp, double* g) const {
  for (const Leaf& L : leaves_) leaf_roots(L, t, y, yp, discrete_.data(), g + L.root0);
}

}  // namespace fchps
