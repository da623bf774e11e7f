#include "fchps/framework/model.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "fchps/framework/settings.hpp"  // number_text
#include "fchps/framework/text.hpp"

namespace fchps {

// ---------------------------------------------------------------- Parameter
Parameter::Parameter(Component& owner, std::string name, double value, std::string unit,
                     std::string description, Bounds bounds)
    : owner_(owner),
      name_(std::move(name)),
      unit_(std::move(unit)),
      description_(std::move(description)),
      bounds_(bounds) {
  for (const Parameter* p : owner_.parameters_)
    if (p->name_ == name_) throw ModelError(owner_.type_name() + ": parameter '" + name_ + "' declared twice");
  owner_.parameters_.push_back(this);
  set(value);
}

Parameter::Parameter(Component& owner, std::string name, StoredIn storage, std::string unit,
                     std::string description, Bounds bounds)
    : Parameter(owner, std::move(name), *storage.field, std::move(unit), std::move(description), bounds) {
  value_ = storage.field;  // the default was checked by the delegated constructor
}

std::string Parameter::path() const {
  const std::string base = owner_.path();
  return base.empty() ? name_ : base + "." + name_;
}

std::string Parameter::key_path() const {
  const std::string base = owner_.path();
  return base.empty() ? key() : base + "." + key();
}

namespace {

// "(0, inf)", "[0, 1]": the bounds as an interval (the upper end is closed when finite).
std::string interval(const Bounds& b) {
  std::ostringstream s;
  s << (b.lo_open || !std::isfinite(b.lo) ? "(" : "[") << number_text(b.lo) << ", " << number_text(b.hi)
    << (std::isfinite(b.hi) ? "]" : ")");
  return s.str();
}

}  // namespace

void Parameter::set(double value) {
  std::ostringstream why;
  if (!std::isfinite(value)) {
    why << "is not a finite number";
  } else if (value < bounds_.lo || (bounds_.lo_open && value == bounds_.lo)) {
    why << "must be " << (bounds_.lo_open ? "> " : ">= ") << number_text(bounds_.lo);
  } else if (value > bounds_.hi) {
    why << "must be <= " << number_text(bounds_.hi);
  }
  if (!why.str().empty()) {
    // By the key users write (r.R_Ohm), with the value, the bounds and what it is.
    const std::string unit = unit_ == "1" ? "" : " " + unit_;
    std::ostringstream msg;
    msg << "parameter '" << key_path() << "' (" << owner_.type_name() << (description_.empty() ? "" : ": ")
        << description_ << ") = " << number_text(value) << unit << " is outside " << interval(bounds_) << unit << ": it "
        << why.str();
    throw ModelError(msg.str());
  }
  *value_ = value;
}

// ---------------------------------------------------------------- Port
Port::Port(Component& owner, std::string name, const PortType& type)
    : owner_(owner), name_(std::move(name)), type_(type) {
  for (const Port* p : owner_.ports_)
    if (p->name_ == name_) throw ModelError("port '" + path() + "' declared twice");
  const auto index = static_cast<int32_t>(owner_.ports_.size());
  owner_.ports_.push_back(this);
  for (const auto& spec : type_.vars)
    vars_.push_back(Var{owner_.add_port_variable(spec, name_, index)});
}

std::string Port::path() const {
  const std::string base = owner_.path();
  return base.empty() ? name_ : base + "." + name_;
}

const PortType& real_input_type() {
  static const PortType type{"signal", {{"u", PortVarKind::Input}}, false, ""};
  return type;
}
const PortType& real_output_type() {
  static const PortType type{"signal", {{"y", PortVarKind::Output}}, false, ""};
  return type;
}

RealInput::RealInput(Component& owner, std::string name, std::string unit)
    : Port(owner, std::move(name), real_input_type()), u(var(0)), unit_(std::move(unit)) {}

RealOutput::RealOutput(Component& owner, std::string name, VarOptions options)
    : Port(owner, std::move(name), real_output_type()), y(var(0)) {
  // Outputs are unknowns of their block: let the block give them a unit and nominal.
  auto* atomic = dynamic_cast<AtomicComponent*>(&owner);
  if (atomic) atomic->vars_[y.index].options = std::move(options);
}

std::string RealOutput::unit() const {
  const auto* atomic = dynamic_cast<const AtomicComponent*>(&owner());
  return atomic ? atomic->variables()[y.index].options.unit : std::string();
}

int64_t JacobianWriter::slot(int32_t row, int32_t var) const {
  const auto* first = entries_ + row_begin_[row];
  const auto* last = entries_ + row_begin_[row + 1];
  const auto* it = std::lower_bound(first, last, var, [](const std::pair<int32_t, int64_t>& e, int32_t v) { return e.first < v; });
  if (it == last || it->first != var)
    throw ModelError("hand-written Jacobian of '" + component_->path() + "' (" + component_->type_name() +
                     ") writes equation '" + component_->equation_names()[row] + "' / variable '" +
                     component_->variables()[var].name + "', which its residual does not depend on");
  return it->second;
}

// ---------------------------------------------------------------- Component
Component::Component(std::string name) : name_(std::move(name)) {
  if (name_.empty() || name_.find('.') != std::string::npos || name_.find(' ') != std::string::npos)
    throw ModelError("component name '" + name_ + "' must be non-empty, without '.' or spaces");
}

std::string Component::path() const {
  if (!parent_) return "";
  const std::string base = parent_->path();
  return base.empty() ? name_ : base + "." + name_;
}

Port& Component::port(const std::string& name) const {
  std::vector<std::string> names;
  for (Port* p : ports_) {
    if (p->name() == name) return *p;
    names.push_back(p->name());
  }
  throw ModelError(type_name() + " '" + path() + "' has no port '" + name + "' (ports: " +
                   join_names(names) + ")");
}

int32_t Component::add_port_variable(const PortVarSpec&, const std::string& port_name, int32_t) {
  throw ModelError(type_name() + " '" + name_ + "': port '" + port_name +
                   "' can only be declared on an atomic component; a composite exposes inner ports");
}

std::vector<std::string> Component::parameter_paths() const {
  std::vector<std::string> out;
  visit([&](const Component& c) {
    for (const Parameter* p : c.parameters()) out.push_back(p->path());
  });
  // Paths relative to this component.
  const std::string base = path();
  if (!base.empty())
    for (auto& s : out) s = s.substr(base.size() + 1);
  return out;
}

std::vector<std::string> Component::parameter_keys() const {
  std::vector<std::string> out;
  const std::string base = path();
  visit([&](const Component& c) {
    for (const Parameter* p : c.parameters()) out.push_back(base.empty() ? p->key_path() : p->key_path().substr(base.size() + 1));
  });
  return out;
}

Parameter* Component::parameter_by_key(const std::string& rel) const {
  // Keys have no dots: the owner's path is everything before the last one.
  const auto dot = rel.rfind('.');
  const Component* c = this;
  if (dot != std::string::npos) {
    const std::string owner = rel.substr(0, dot);
    for (std::size_t start = 0; c;) {
      const auto next = owner.find('.', start);
      const auto* comp = dynamic_cast<const Composite*>(c);
      c = comp ? comp->child(owner.substr(start, next == std::string::npos ? std::string::npos : next - start)) : nullptr;
      if (next == std::string::npos) break;
      start = next + 1;
    }
  }
  if (!c) return nullptr;
  const std::string key = dot == std::string::npos ? rel : rel.substr(dot + 1);
  for (Parameter* p : c->parameters())
    if (p->key() == key) return p;
  return nullptr;
}

Parameter& Component::parameter(const std::string& rel) const {
  const Component* c = this;
  std::string rest = rel;
  for (std::size_t dot; (dot = rest.find('.')) != std::string::npos;) {
    const auto* comp = dynamic_cast<const Composite*>(c);
    Component* next = comp ? comp->child(rest.substr(0, dot)) : nullptr;
    if (!next) {
      c = nullptr;
      break;
    }
    c = next;
    rest = rest.substr(dot + 1);
  }
  if (c)
    for (Parameter* p : c->parameters())
      if (p->name() == rest) return *p;
  std::string msg = "unknown parameter '" + rel + "'";
  const auto near = close_matches(rel, parameter_paths());
  if (!near.empty()) msg += "; did you mean " + join_names(near) + "?";
  throw ModelError(msg);
}

// ---------------------------------------------------------------- AtomicComponent
Var AtomicComponent::variable(const std::string& name, VarOptions options) {
  for (const auto& v : vars_)
    if (v.name == name) throw ModelError(type_name() + ": variable '" + name + "' declared twice");
  vars_.push_back(VarDecl{name, std::move(options), Role::Internal, -1});
  return Var{static_cast<int32_t>(vars_.size() - 1)};
}

VarArray AtomicComponent::variable_array(const std::string& name, int count, VarOptions options) {
  VarArray a{static_cast<int32_t>(vars_.size()), count};
  for (int k = 0; k < count; ++k)
    vars_.push_back(VarDecl{name + "[" + std::to_string(k) + "]", options, Role::Internal, -1});
  return a;
}

Eq AtomicComponent::equation(const std::string& name, EqOptions options) {
  eqs_.push_back(name);
  constant_jacobian_rows_.push_back(options.constant_jacobian);
  return Eq{static_cast<int32_t>(eqs_.size() - 1)};
}

EqArray AtomicComponent::equation_array(const std::string& name, int count, EqOptions options) {
  EqArray a{static_cast<int32_t>(eqs_.size()), count};
  for (int k = 0; k < count; ++k) {
    eqs_.push_back(name + "[" + std::to_string(k) + "]");
    constant_jacobian_rows_.push_back(options.constant_jacobian);
  }
  return a;
}

void AtomicComponent::observable(std::string name, std::string unit, std::string description,
                                 std::function<double(const Reading&)> value) {
  for (const auto& o : observables_)
    if (o.name == name) throw ModelError(type_name() + ": observable '" + name + "' declared twice");
  for (const auto& v : vars_)
    if (v.name == name) throw ModelError(type_name() + ": observable '" + name + "' has the name of a variable");
  observables_.push_back({std::move(name), std::move(unit), std::move(description), std::move(value)});
}

Discrete AtomicComponent::discrete(const std::string& name, double initial) {
  discrete_.emplace_back(name, initial);
  return Discrete{static_cast<int32_t>(discrete_.size() - 1)};
}

int32_t AtomicComponent::add_port_variable(const PortVarSpec& spec, const std::string& port_name,
                                           int32_t port_index) {
  Role role = Role::Across;
  switch (spec.kind) {
    case PortVarKind::Across: role = Role::Across; break;
    case PortVarKind::Through: role = Role::Through; break;
    case PortVarKind::Input: role = Role::Input; break;
    case PortVarKind::Output: role = Role::Output; break;
  }
  VarOptions options;
  options.unit = spec.unit;
  options.nominal = spec.nominal;
  const std::string name = spec.kind == PortVarKind::Input || spec.kind == PortVarKind::Output
                               ? port_name
                               : port_name + "." + spec.name;
  vars_.push_back(VarDecl{name, options, role, port_index});
  return static_cast<int32_t>(vars_.size() - 1);
}

// ---------------------------------------------------------------- Composite
void Composite::check_child_name(const std::string& name) const {
  if (child(name)) throw ModelError("'" + path() + "' already has a component named '" + name + "'");
}

Component& Composite::add(std::unique_ptr<Component> child) {
  check_child_name(child->name());
  Component& ref = *child;
  adopt(std::move(child));
  return ref;
}

void Composite::adopt(std::unique_ptr<Component> c) {
  c->parent_ = this;
  children_.push_back(std::move(c));
}

Component* Composite::child(const std::string& name) const {
  for (const auto& c : children_)
    if (c->name() == name) return c.get();
  return nullptr;
}

bool Composite::contains(const Component& c) const {
  for (const Component* p = &c; p; p = p->parent())
    if (p == this) return true;
  return false;
}

void Composite::connect(Port& a, Port& b) {
  const std::string where = path().empty() ? name() : path();
  for (Port* p : {&a, &b})
    if (!contains(p->owner()) || &p->owner() == this)
      throw ModelError("connect in '" + where + "': port '" + p->path() +
                       "' does not belong to a component inside it");
  if (&a == &b) throw ModelError("connect in '" + where + "': port '" + a.path() + "' connected to itself");
  if (a.type().domain != b.type().domain || a.size() != b.size())
    throw ModelError("connect in '" + where + "': cannot connect '" + a.path() + "' (" +
                     a.type().domain + ") to '" + b.path() + "' (" + b.type().domain + ")");
  connections_.emplace_back(&a, &b);
}

Port& Composite::expose(Port& inner, const std::string& name) {
  if (!contains(inner.owner()) || &inner.owner() == this)
    throw ModelError("'" + path() + "' cannot expose port '" + inner.path() + "' of a foreign component");
  for (const auto& e : exposed_)
    if (e.first == name) throw ModelError("'" + path() + "' exposes two ports named '" + name + "'");
  exposed_.emplace_back(name, &inner);
  return inner;
}

void Composite::leave_open(Port& port) {
  if (!contains(port.owner()) || &port.owner() == this)
    throw ModelError("'" + path() + "' cannot leave open port '" + port.path() + "' of a foreign component");
  open_.push_back(&port);
}

void Composite::alias(const std::string& name, const std::string& inner_path) {
  if (name.empty() || name.find('.') != std::string::npos)
    throw ModelError("'" + path() + "': alias '" + name + "' must be a plain name");
  for (const auto& a : aliases_)
    if (a.first == name) throw ModelError("'" + path() + "' has two aliases named '" + name + "'");
  aliases_.emplace_back(name, inner_path);
}

Port& Composite::port(const std::string& name) const {
  std::vector<std::string> names;
  for (const auto& e : exposed_) {
    if (e.first == name) return *e.second;
    names.push_back(e.first);
  }
  throw ModelError("composite '" + path() + "' exposes no port '" + name + "' (ports: " +
                   join_names(names) + ")");
}

void Composite::visit(const std::function<void(const Component&)>& f) const {
  f(*this);
  for (const auto& c : children_) c->visit(f);
}

}  // namespace fchps
