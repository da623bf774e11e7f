// Modelling concepts: variables, parameters, equations, ports (connectors),
// atomic components with templated residuals, and composites that connect
// them. Nothing here knows about the solver: the Assembly (assembly.hpp)
// flattens a component tree into one DAE F(t, y, y') = 0.
#pragma once

#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "fchps/framework/scalar.hpp"
#include "fchps/framework/units.hpp"

namespace fchps {

// Every modelling mistake (bad parameter, unconnected input, singular
// structure, ...) is a ModelError whose message names what is wrong.
class ModelError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A failure a component finds while the model runs, at time t (an event
// handler that sees the voltage of a constant-power load collapse, a
// controller left without a gain): not a modelling mistake, but the run
// cannot go on. Components throw it without knowing the solver; the solver
// reports it as its own failure (SolverError) with the same message and time.
class ComponentError : public std::runtime_error {
 public:
  ComponentError(const std::string& what, double t) : std::runtime_error(what), time(t) {}
  double time;
};

class Component;
class AtomicComponent;
class Composite;

// ---------------------------------------------------------------- handles
// Handles are plain local indices, resolved once; equations never look up names.
struct Var { int32_t index = -1; };
struct Eq { int32_t index = -1; };
struct Discrete { int32_t index = -1; };
struct VarArray {
  int32_t first = 0, count = 0;
  Var operator[](int k) const { return Var{first + k}; }
  int size() const { return count; }
};
struct EqArray {
  int32_t first = 0, count = 0;
  Eq operator[](int k) const { return Eq{first + k}; }
  int size() const { return count; }
};

// A row whose derivatives dF/dy and dF/dy' are constant: the row is affine
// in y and y' with coefficients from parameters only (not from t, the
// discrete states or anything else that changes during a run), like a
// diffusion stencil or a mean. The framework evaluates such rows' Jacobian
// once per run and leaves them out of the AD colouring, so the rows that
// are not affine decide the number of AD sweeps. Tested for every library
// type that declares one.
struct EqOptions {
  bool constant_jacobian = false;
};

// Sign constraint handed to IDASetConstraints.
enum class Sign { None, NonNegative, Positive, NonPositive, Negative };

struct VarOptions {
  std::string unit = "1";
  double nominal = 1.0;   // typical magnitude: absolute tolerance = atol * nominal
  double start = 0.0;     // initial value (differential) or guess (algebraic)
  double start_der = 0.0; // guess of the time derivative
  double abs_tol = 0.0;   // > 0 overrides atol * nominal for this variable
  Sign sign = Sign::None;
  // The physical range (a mass >= 0): a run whose state leaves it fails,
  // naming the variable. Checked after initialisation and at every output,
  // not handed to the integrator (unlike `sign`).
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  std::string description;
};

// What a variable is to the connection logic.
enum class Role { Internal, Across, Through, Input, Output };

struct VarDecl {
  std::string name;  // local name, e.g. "v" or "p.i" or "c_s[3]"
  VarOptions options;
  Role role = Role::Internal;
  int32_t port = -1;  // index into the owner's ports for port variables
};

// ---------------------------------------------------------------- parameters
struct Bounds {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false;
  static Bounds positive() { return {0.0, std::numeric_limits<double>::infinity(), true}; }
  static Bounds non_negative() { return {0.0, std::numeric_limits<double>::infinity(), false}; }
  static Bounds range(double lo, double hi) { return {lo, hi, false}; }
};

// A named physical constant of a component: its one home. Read it in
// equations as R(); set it from outside by path ("r1.R") through
// Component::set_parameter, which checks the bounds.
// A Parameter keeps its value itself, or in a field of a parameter struct its
// component holds (StoredIn{&params_.L}) when functions outside the component
// take that struct: the struct is then the value's one home, and setting the
// parameter by key changes what those functions see.
struct StoredIn {
  double* field;
};

class Parameter {
 public:
  Parameter(Component& owner, std::string name, double value, std::string unit,
            std::string description = "", Bounds bounds = {});
  // The value lives in *storage.field (its present value is the default).
  Parameter(Component& owner, std::string name, StoredIn storage, std::string unit,
            std::string description = "", Bounds bounds = {});
  Parameter(const Parameter&) = delete;
  Parameter& operator=(const Parameter&) = delete;

  double operator()() const { return *value_; }
  double value() const { return *value_; }
  void set(double value);  // throws ModelError naming the parameter path

  const std::string& name() const { return name_; }
  const std::string& unit() const { return unit_; }
  const std::string& description() const { return description_; }
  const Bounds& bounds() const { return bounds_; }
  std::string path() const;
  // The name users write, with its unit (units.hpp): "R_Ohm", "soc0".
  std::string key() const { return unit_key(name_, unit_); }
  // path() with key() for the name: "r.R_Ohm", the name in files and on the command line.
  std::string key_path() const;

 private:
  Component& owner_;
  std::string name_, unit_, description_;
  Bounds bounds_;
  double own_ = 0.0;
  double* value_ = &own_;  // own_ or a field of the owner's parameter struct
};

// ---------------------------------------------------------------- ports
// Variables of a connector: across variables are equal in a connection set,
// through variables sum to zero (positive into the component), signals are
// one output driving any number of inputs.
enum class PortVarKind { Across, Through, Input, Output };
struct PortVarSpec {
  std::string name;
  PortVarKind kind;
  std::string unit = "1";
  double nominal = 1.0;
};
struct PortType {
  std::string domain;  // ports connect only within one domain
  std::vector<PortVarSpec> vars;
  // Set for domains whose across variable is a potential defined only up to
  // a constant (electrical): every connected network then needs a port
  // marked as reference. The message says how to fix a missing one.
  bool needs_reference = false;
  std::string unreferenced_hint;
};

class Port {
 public:
  Port(Component& owner, std::string name, const PortType& type);
  Port(const Port&) = delete;
  Port& operator=(const Port&) = delete;
  virtual ~Port() = default;

  Component& owner() const { return owner_; }
  const std::string& name() const { return name_; }
  std::string path() const;
  const PortType& type() const { return type_; }
  Var var(int k) const { return vars_[k]; }
  int size() const { return static_cast<int>(vars_.size()); }
  // A reference port fixes the potential of the network it is connected to (a Ground).
  bool is_reference() const { return reference_; }
  void mark_reference() { reference_ = true; }

 private:
  Component& owner_;
  std::string name_;
  const PortType& type_;
  std::vector<Var> vars_;
  bool reference_ = false;
};

const PortType& real_input_type();
const PortType& real_output_type();

// Causal signal ports for blocks: one real value each. A signal carries a
// unit: an output's is the unit of its variable (VarOptions::unit, "1" if
// not given); an input may declare the unit it expects, and then the
// Assembly refuses an output of another unit driving it. An input declared
// without one ("", the default) accepts any signal (a gain, a sum).
class RealInput : public Port {
 public:
  RealInput(Component& owner, std::string name, std::string unit = "");
  const std::string& unit() const { return unit_; }  // "": unspecified
  Var u;

 private:
  std::string unit_;
};
class RealOutput : public Port {
 public:
  RealOutput(Component& owner, std::string name, VarOptions options = {});
  std::string unit() const;  // the unit of y ("" if the owner is not atomic)
  Var y;
};

// ---------------------------------------------------------------- residual access
// The view a component's equations get: local unknowns, their derivatives,
// its residual slots and its discrete states. T is double, Jet or Tracer.
template <class T>
class Local {
 public:
  Local(T time, const T* x, const T* xp, T* r, const double* discrete)
      : t(time), x_(x), xp_(xp), r_(r), d_(discrete) {}
  const T t;
  const T& operator()(Var v) const { return x_[v.index]; }
  const T& der(Var v) const { return xp_[v.index]; }
  T& operator[](Eq e) { return r_[e.index]; }
  double operator()(Discrete d) const { return d_[d.index]; }
  // False in an AD sweep that takes only the rows not declared
  // constant_jacobian: a component may then skip computing those rows
  // (whatever it writes there is not read).
  bool constant_rows_wanted() const { return constant_rows_wanted_; }
  void want_constant_rows(bool wanted) { constant_rows_wanted_ = wanted; }

 private:
  const T* x_;
  const T* xp_;
  T* r_;
  const double* d_;
  bool constant_rows_wanted_ = true;
};

// Where a hand-written component Jacobian goes: add(eq, var, dF/dy, dF/dy')
// accumulates a_j dF/dy_j + b_j dF/dy'_j into the entry's CSC slot. Only
// entries inside the traced pattern may be written.
class JacobianWriter {
 public:
  void add(Eq eq, Var v, double dF_dy, double dF_dyp = 0.0) {
    const int32_t g = global_[v.index];
    values_[slot(eq.index, v.index)] += a_[g] * dF_dy + b_[g] * dF_dyp;
  }

 private:
  friend class Assembly;
  int64_t slot(int32_t row, int32_t var) const;
  const int32_t* global_ = nullptr;
  const double* a_ = nullptr;
  const double* b_ = nullptr;
  double* values_ = nullptr;
  const int32_t* row_begin_ = nullptr;                  // per local row
  const std::pair<int32_t, int64_t>* entries_ = nullptr;  // (local var, slot), sorted per row
  const AtomicComponent* component_ = nullptr;
};

// What an event handler may read and change.
enum class EventKind { Time, Sample, Root };
class EventContext {
 public:
  EventContext(double t, EventKind kind, int which, const double* y, const double* yp,
               double* discrete, const int32_t* global_index, std::string* stop_reason = nullptr)
      : t(t), kind(kind), which(which), y_(y), yp_(yp), d_(discrete), g_(global_index), stop_(stop_reason) {}
  const double t;
  const EventKind kind;
  const int which;  // root index for Root events
  double operator()(Var v) const { return y_[g_[v.index]]; }
  double der(Var v) const { return yp_[g_[v.index]]; }
  double operator()(Discrete d) const { return d_[d.index]; }
  void set(Discrete d, double value) { d_[d.index] = value; }
  // Ends the run here, successfully (a discharge reaching its cut-off
  // voltage); the reason goes into the results. Errors throw instead.
  void stop(const std::string& reason) {
    if (stop_ && stop_->empty()) *stop_ = reason;
  }

 private:
  const double* y_;
  const double* yp_;
  double* d_;
  const int32_t* g_;
  std::string* stop_;
};

// What an observable reads at an output: the component's own variables and
// discrete states.
class Reading {
 public:
  Reading(const double* y, const int32_t* global_index, const double* discrete)
      : y_(y), g_(global_index), d_(discrete) {}
  double operator()(Var v) const { return y_[g_[v.index]]; }
  double operator()(Discrete d) const { return d_[d.index]; }

 private:
  const double* y_;
  const int32_t* g_;
  const double* d_;
};

// A named quantity computed from a component's state at each output (a
// power v i, the extreme of a concentration field, an inventory): recorded
// like a variable, by path, but no row of the DAE, so it costs the Jacobian
// nothing.
struct Observable {
  std::string name, unit, description;
  std::function<double(const Reading&)> value;
};

// What a component's output check may report: a condition under which the
// results at this output are doubtful (a mesh out of its accuracy). `key`
// names the condition within the component; the Simulation keeps the first
// message of each (component, key) and drops the rest, so ask wants(key)
// before composing a message.
class OutputWarnings {
 public:
  virtual ~OutputWarnings() = default;
  virtual bool wants(const char* key) const = 0;
  virtual void warn(const char* key, const std::string& message) = 0;
};

// ---------------------------------------------------------------- components
class Component {
 public:
  explicit Component(std::string name);
  Component(const Component&) = delete;
  Component& operator=(const Component&) = delete;
  virtual ~Component() = default;

  const std::string& name() const { return name_; }
  std::string path() const;  // dotted path from the root, without the root's name
  Component* parent() const { return parent_; }
  virtual std::string type_name() const = 0;

  const std::vector<Port*>& ports() const { return ports_; }
  virtual Port& port(const std::string& name) const;
  const std::vector<Parameter*>& parameters() const { return parameters_; }

  // Parameters anywhere below this component, by relative path ("r1.R").
  Parameter& parameter(const std::string& path) const;
  void set_parameter(const std::string& path, double value) const { parameter(path).set(value); }
  std::vector<std::string> parameter_paths() const;
  // The same by the users' names, with units ("r1.R_Ohm"); nullptr if none.
  Parameter* parameter_by_key(const std::string& key_path) const;
  std::vector<std::string> parameter_keys() const;  // relative to this component
  virtual void visit(const std::function<void(const Component&)>& f) const { f(*this); }

 protected:
  friend class Port;
  friend class Parameter;
  friend class Composite;
  virtual int32_t add_port_variable(const PortVarSpec& spec, const std::string& port_name,
                                    int32_t port_index);
  std::vector<Port*> ports_;
  std::vector<Parameter*> parameters_;

 private:
  std::string name_;
  Component* parent_ = nullptr;
};

// A component with its own equations. Derive through Atomic<Derived> and
// write `template <class T> void equations(Local<T>&) const` once.
class AtomicComponent : public Component {
 public:
  using Component::Component;

  const std::vector<VarDecl>& variables() const { return vars_; }
  const std::vector<Observable>& observables() const { return observables_; }
  const std::vector<std::string>& equation_names() const { return eqs_; }
  const std::vector<std::pair<std::string, double>>& discrete_states() const { return discrete_; }
  int variable_count() const { return static_cast<int>(vars_.size()); }
  int equation_count() const { return static_cast<int>(eqs_.size()); }

  virtual void residual(Local<double>& e) const = 0;
  virtual void residual(Local<Jet>& e) const = 0;
  virtual void residual(Local<Tracer>& e) const = 0;

  // Optional hand-written Jacobian, used instead of AD when present (tests
  // compare it with AD). Return false to use AD.
  virtual bool jacobian(const Local<double>& e, JacobianWriter& J) const { (void)e; (void)J; return false; }
  // True if dF/dy' depends on nothing that changes during a run (not on t, y,
  // y' or the discrete states: equations linear in y' with coefficients
  // from parameters): the framework then evaluates it once. Tested for
  // every library type that says so.
  virtual bool constant_mass() const { return false; }
  // True for a row declared with EqOptions::constant_jacobian.
  bool constant_jacobian_row(int row) const { return constant_jacobian_rows_[row] != 0; }

  // Initial values and guesses, after parameters are set. x/xp hold the
  // declared starts on entry; override to derive them from parameters.
  virtual void start(double* x, double* xp) const { (void)x; (void)xp; }
  // Discrete states at the start time t0 (after the declared initial values),
  // e.g. which segment of a profile t0 falls in.
  virtual void reset(double t0, double* discrete) const { (void)t0; (void)discrete; }

  // Events. Time events are known breakpoints (a load step); a sampled
  // block declares its period; roots are state events located by IDA.
  virtual std::vector<double> time_events(double t0, double t_end) const {
    (void)t0; (void)t_end;
    return {};
  }
  virtual double sample_period() const { return 0.0; }  // 0: not sampled
  virtual double sample_offset() const { return 0.0; }
  virtual int root_count() const { return 0; }
  virtual void roots(const Local<double>& e, double* g) const { (void)e; (void)g; }
  // Throws ComponentError when the run cannot go on.
  virtual void on_event(EventContext& ctx) const { (void)ctx; }
  // True if this component's events keep its outputs continuous and change
  // slopes only slightly (a ramped hold, interpolated noise): when all the
  // events at an instant are such and leave the residual unchanged, the
  // integrator goes on without a restart. A kink that matters (a ramp
  // profile's breakpoint) must restart: BDF's history holds the old slope.
  virtual bool continuous_events() const { return false; }

  // A cheap a-posteriori check of the component's own state, called at every
  // output the Simulation emits (not at every step) with the local values
  // there, when checks_outputs() is true (asked once, at set-up).
  virtual bool checks_outputs() const { return false; }
  virtual void check_output(const Local<double>& e, OutputWarnings& w) const { (void)e; (void)w; }

 protected:
  Var variable(const std::string& name, VarOptions options = {});
  VarArray variable_array(const std::string& name, int count, VarOptions options = {});
  Eq equation(const std::string& name, EqOptions options = {});
  EqArray equation_array(const std::string& name, int count, EqOptions options = {});
  Discrete discrete(const std::string& name, double initial);
  void observable(std::string name, std::string unit, std::string description,
                  std::function<double(const Reading&)> value);
  // The unit of a variable declared without one (a signal output whose unit an argument gives).
  void set_unit(Var v, std::string unit) { vars_[v.index].options.unit = std::move(unit); }

 private:
  friend class RealOutput;  // gives its output variable a unit and nominal
  int32_t add_port_variable(const PortVarSpec& spec, const std::string& port_name,
                            int32_t port_index) override;
  std::vector<VarDecl> vars_;
  std::vector<std::string> eqs_;
  std::vector<char> constant_jacobian_rows_;  // per row: EqOptions::constant_jacobian
  std::vector<std::pair<std::string, double>> discrete_;
  std::vector<Observable> observables_;
};

// CRTP glue: instantiates Derived::residual<T> for every scalar type.
template <class Derived>
class Atomic : public AtomicComponent {
 public:
  using AtomicComponent::AtomicComponent;
  void residual(Local<double>& e) const final { self().template equations<double>(e); }
  void residual(Local<Jet>& e) const final { self().template equations<Jet>(e); }
  void residual(Local<Tracer>& e) const final { self().template equations<Tracer>(e); }

 private:
  const Derived& self() const { return static_cast<const Derived&>(*this); }
};

// A component made of components: a readable schematic of connections.
class Composite : public Component {
 public:
  using Component::Component;
  std::string type_name() const override { return "Composite"; }

  template <class T, class... Args>
  T& add(std::string name, Args&&... args) {
    check_child_name(name);
    auto child = std::make_unique<T>(std::move(name), std::forward<Args>(args)...);
    T& ref = *child;
    adopt(std::move(child));
    return ref;
  }
  // A part built elsewhere (by a registry's factory), adopted as a child.
  Component& add(std::unique_ptr<Component> child);
  void connect(Port& a, Port& b);
  // Make an inner port reachable from outside under `name`.
  Port& expose(Port& inner, const std::string& name);
  // Another name for an inner variable or observable, for recording and
  // figures: alias("v", "scale.v") makes "<this>.v" read "<this>.scale.v".
  void alias(const std::string& name, const std::string& inner_path);
  const std::vector<std::pair<std::string, std::string>>& aliases() const { return aliases_; }
  // A physical port left unconnected on purpose (its flows are zero); any
  // other unconnected one is a mistake the Assembly reports by name.
  void leave_open(Port& port);
  const std::vector<const Port*>& left_open() const { return open_; }

  const std::vector<std::unique_ptr<Component>>& children() const { return children_; }
  const std::vector<std::pair<Port*, Port*>>& connections() const { return connections_; }
  Component* child(const std::string& name) const;
  Port& port(const std::string& name) const override;
  const std::vector<std::pair<std::string, Port*>>& exposed() const { return exposed_; }
  void visit(const std::function<void(const Component&)>& f) const override;

 private:
  void check_child_name(const std::string& name) const;
  void adopt(std::unique_ptr<Component> child);
  bool contains(const Component& c) const;
  std::vector<std::unique_ptr<Component>> children_;
  std::vector<std::pair<Port*, Port*>> connections_;
  std::vector<std::pair<std::string, Port*>> exposed_;
  std::vector<std::pair<std::string, std::string>> aliases_;
  std::vector<const Port*> open_;
};

}  // namespace fchps
