#include "fchps/app/model_file.hpp"

#include <filesystem>
#include <map>
#include <set>

#include "fchps/app/input_file.hpp"
#include "fchps/components/library.hpp"
#include "fchps/framework/connectivity.hpp"
#include "fchps/framework/text.hpp"
#include "fchps/systems/battery_systems.hpp"
#include "fchps/systems/figures.hpp"
#include "fchps/systems/hybrid_parts.hpp"

namespace fs = std::filesystem;

namespace fchps {

namespace {

// Top-level tables that are not instances.
const std::set<std::string> kReserved = {"model", "run", "roles", "addon"};

constexpr int kMaxDepth = 16;  // sub-model nesting: deeper is a cycle or a mistake

std::string first_part(const std::string& key) { return key.substr(0, key.find('.')); }

[[noreturn]] void fail(const std::string& where, const std::string& why) { throw SettingError(where + ": " + why); }

class Loader {
 public:
  explicit Loader(GivenValues& given) : given_(given) {}

  // The composite of the file at `path`, named `name`, its keys under `prefix`.
  std::unique_ptr<Composite> load(const std::string& path, const std::string& name, const std::string& prefix, int depth,
                                  const std::string& included_at) {
    if (depth > kMaxDepth)
      fail(included_at, "model files nested deeper than " + std::to_string(kMaxDepth) + " (a file that includes itself?)");
    InputFile f = read(path, included_at);
    f.text("model.name", "");
    f.text("model.description", "");
    const auto connections = f.text_rows("model.connect");
    f.texts("model.record");
    const auto open = f.texts("model.open");
    std::vector<std::pair<std::string, std::string>> ports;
    for (const auto& key : f.keys())
      if (key.rfind("model.ports.", 0) == 0) ports.emplace_back(key.substr(12), f.text(key, ""));
    for (const auto& key : f.keys())
      if (first_part(key) == "model" && key != "model.name" && key != "model.description" && key != "model.connect" &&
          key != "model.record" && key != "model.open" && key.rfind("model.ports.", 0) != 0)
        fail(at(f, key), "unknown key '" + key + "' in [model] (known: name, description, connect, record, ports, open)");
    if (depth > 0) {
      // A part: its own run settings and roles are its file's business as a system, not here.
      for (const auto& key : f.keys())
        if (first_part(key) == "run" || first_part(key) == "roles" || first_part(key) == "addon") f.take(key);
      f.give_to(given_, prefix, /*only_if_absent=*/true);
    }

    auto composite = std::make_unique<Composite>(name);
    std::vector<std::string> instances;
    for (const auto& key : f.keys()) {
      const std::string inst = first_part(key);
      if (key == inst) fail(at(f, key), "'" + key + "' is a key outside any table; components are tables ([" + key + "])");
      if (!kReserved.count(inst) && std::find(instances.begin(), instances.end(), inst) == instances.end())
        instances.push_back(inst);
    }
    for (const auto& inst : instances) build_instance(f, path, *composite, inst, prefix, depth);
    for (const auto& [pair, line] : connections) {
      const std::string where = f.source() + ":" + std::to_string(line);
      if (pair.size() != 2) fail(where, "a connection is a pair of ports [\"a.p\", \"b.n\"]");
      try {
        composite->connect(port(*composite, pair[0]), port(*composite, pair[1]));
      } catch (const ModelError& e) {
        fail(where, e.what());
      }
    }
    for (const auto& [outer, inner] : ports) {
      try {
        composite->expose(port(*composite, inner), outer);
      } catch (const ModelError& e) {
        fail(at(f, "model.ports." + outer), e.what());
      }
    }
    for (const auto& name_of_port : open) {
      try {
        composite->leave_open(port(*composite, name_of_port));
      } catch (const ModelError& e) {
        fail(at(f, "model.open"), e.what());
      }
    }
    return composite;
  }

  // Where a component was written: its table's file and line.
  std::string origin(const Component& c) const {
    for (const Component* p = &c; p; p = p->parent())
      if (const auto it = origins_.find(p); it != origins_.end()) return it->second;
    return "";
  }

 private:
  static std::string at(const InputFile& f, const std::string& key) {
    return f.source() + ":" + std::to_string(f.line(key));
  }

  static InputFile read(const std::string& path, const std::string& included_at) {
    try {
      return InputFile::load(path);
    } catch (const InputFileError& e) {
      if (included_at.empty()) throw;
      throw SettingError(included_at + ": in the model file it names: " + e.what());
    }
  }

  void build_instance(const InputFile& f, const std::string& path, Composite& composite, const std::string& inst,
                      const std::string& prefix, int depth) {
    const std::string where = at(f, inst), key_prefix = prefix + inst + ".";
    const Given* type = given_.find(key_prefix + "type");
    const Given* model = given_.find(key_prefix + "model");
    if (type && model) fail(where, "instance '" + inst + "' gives both a type and a model; it is one or the other");
    if (!type && !model)
      fail(where, "table [" + inst + "] is no component: give it a type (a library type, see `fchps types`) or a model "
                  "(a model file)");
    if (model) {
      const SettingSpec spec{key_prefix + "model", "1", "a model file", SettingKind::Text, {}, {}, 0};
      const fs::path sub = fs::path(path).parent_path() / read_text(spec, *model);
      auto part = load(sub.string(), inst, key_prefix, depth + 1, model->origin);
      origins_[part.get()] = where;
      composite.add(std::move(part));
      return;
    }
    const SettingSpec spec{key_prefix + "type", "1", "a library type", SettingKind::Text, {}, {}, 0};
    const std::string type_name = read_text(spec, *type);
    const ComponentType* t = component_library().find(type_name);
    if (!t) {
      std::string why = "unknown component type '" + type_name + "'";
      const auto near = close_matches(type_name, component_library().names());
      why += near.empty() ? " (see `fchps types`)" : "; did you mean " + join_names(near) + "?";
      fail(type->origin, why);
    }
    std::unique_ptr<Component> part;
    try {
      part = t->make(inst, given_, key_prefix);
    } catch (const SettingError&) {
      throw;
    } catch (const ModelError& e) {
      fail(where, "cannot build '" + inst + "' (" + type_name + "): " + e.what());
    }
    for (const auto& name : t->required) {
      const Parameter& p = part->parameter(name);
      if (given_.has(key_prefix + p.key())) continue;
      // Given in another unit, or without one: say so at that key.
      for (const auto& key : given_.keys())
        if (key.rfind(key_prefix, 0) == 0 && (key == key_prefix + name || key.rfind(key_prefix + name + "_", 0) == 0))
          fail(given_.peek(key)->origin, "'" + key + "': the parameter " + name + " of '" + prefix + inst + "' is in " +
                                             p.unit() + ": write " + key_prefix + p.key());
      fail(where, "'" + prefix + inst + "' (" + type_name + ") needs " + p.key() + " [" + p.unit() + "]: " +
                      p.description());
    }
    origins_[part.get()] = where;
    try {
      composite.add(std::move(part));
    } catch (const ModelError& e) {
      fail(where, e.what());
    }
  }

  // "battery.cell.p": the port p of the component battery.cell (or a composite's exposed port).
  static Port& port(const Composite& root, const std::string& path) {
    const auto dot = path.rfind('.');
    if (dot == std::string::npos || dot == 0 || dot + 1 == path.size())
      throw ModelError("'" + path + "' is no port: write <instance>.<port>");
    const std::string owner = path.substr(0, dot);
    const Component* c = &root;
    std::size_t start = 0;
    while (c) {
      const auto next = owner.find('.', start);
      const auto* k = dynamic_cast<const Composite*>(c);
      const std::string part = owner.substr(start, next == std::string::npos ? std::string::npos : next - start);
      const Component* child = k ? k->child(part) : nullptr;
      if (!child) {
        std::vector<std::string> names;
        if (k)
          for (const auto& ch : k->children()) names.push_back(ch->name());
        std::string why = "no component '" + owner.substr(0, next) + "' for port '" + path + "'";
        const auto near = close_matches(part, names);
        if (!near.empty()) why += "; did you mean " + join_names(near) + "?";
        throw ModelError(why);
      }
      c = child;
      if (next == std::string::npos) break;
      start = next + 1;
    }
    return c->port(path.substr(dot + 1));
  }

  GivenValues& given_;
  std::map<const Component*, std::string> origins_;
};

}  // namespace

bool is_model_file(const std::string& path) {
  try {
    return InputFile::load(path).has("model");
  } catch (const InputFileError&) {
    return false;
  }
}

void give_model_file(const std::string& path, GivenValues& given) {
  InputFile f = InputFile::load(path);
  for (const auto& key : f.keys())
    if (first_part(key) == "model") f.take(key);  // structure, read by build_model_file
  f.give_to(given);
}

SystemBuild build_model_file(const std::string& path, GivenValues& given) {
  Loader loader(given);
  const InputFile f = InputFile::load(path);
  std::string name = f.text("model.name", "");
  if (name.empty()) name = fs::path(path).stem().string();
  for (char& ch : name)
    if (ch == '.' || ch == ' ') ch = '_';
  SystemBuild b;
  auto root = loader.load(path, name, "", 0, "");
  // Structural mistakes, each at the table of the instance it concerns.
  std::string problems;
  for (const auto& p : connection_problems(*root)) {
    const std::string where = loader.origin(p.port->owner());
    problems += (problems.empty() ? "" : "\n") + (where.empty() ? path : where) + ": " + p.message;
  }
  if (!problems.empty()) throw SettingError(problems);
  b.model = std::move(root);
  b.start_checks.push_back(check_cell_cut_offs);  // P2D cells anywhere in the file's topology
  b.record = f.texts("model.record");
  if (b.record.empty()) b.record = {"*"};

  // Roles: roles.<name> = "column" or ["a", "b"].
  std::vector<std::pair<std::string, std::string>> role_origins;  // name, where it was written
  for (const auto& key : given.keys()) {
    if (key.rfind("roles.", 0) != 0) continue;
    const Given* g = given.find(key);
    const SettingSpec spec{key, "1", "a role's columns", SettingKind::Texts, {}, {}, 1};
    b.roles.push_back({key.substr(6), read_texts(spec, *g)});
    role_origins.emplace_back(key.substr(6), g->origin);
  }
  try {
    add_role_figures(b);
  } catch (const SettingError& e) {
    // At the line of the role the message is about, else at the [roles] table.
    std::string where = path + ":" + std::to_string(std::max(f.line("roles"), 1));
    const std::string what = e.what();
    for (const auto& [name, origin] : role_origins)
      if (what.find("'" + name + "'") != std::string::npos) {
        where = origin;
        break;
      }
    throw SettingError(where + ": [roles]: " + what);
  }

  // The start: steady_states and init are run.* settings; a fuel cell in the
  // model can be warm-started from its own steady state at the first load.
  const Given* fuel_cell = given.find("run.warm_start.fuel_cell");
  const Given* power = given.find("run.warm_start.power_W");
  if (fuel_cell || power) {
    if (!fuel_cell || !power)
      fail((fuel_cell ? fuel_cell : power)->origin,
           "a warm start needs both run.warm_start.fuel_cell (the part) and run.warm_start.power_W (its first load)");
    const std::string part = read_text({"run.warm_start.fuel_cell", "1", "", SettingKind::Text, {}, {}, 0}, *fuel_cell);
    const double P = read_real({"run.warm_start.power_W", "W", "", SettingKind::Real, Range::above(0, 1e7), {}, 0}, *power);
    try {
      b.options.start_values = fuel_cell_start(P, {}).start_values;
    } catch (const ModelError& e) {
      fail(power->origin, "'run.warm_start.power_W': " + std::string(e.what()));
    }
    if (part != "fc")
      for (auto& [n, v] : b.options.start_values) n = part + n.substr(2);
  }
  return b;
}

}  // namespace fchps
