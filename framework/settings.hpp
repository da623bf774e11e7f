// Settings: the named values that shape a model before it is built (a mesh,
// a load profile, a controller's weights, a tolerance). Each is declared
// once, bound to a member of a plain configuration struct, with its key (the
// unit in the name), unit, finite bounds and a one-line help; the struct's
// initialisers are the defaults. Values arrive as GivenValues from a file or
// a command line, each with its origin, so every refusal says where the bad
// value was written ("sim1.toml:27", "--set"). The same declarations list
// the settings (`fchps list`, `fchps info --parameters`) without building.
#pragma once

#include <functional>
#include <set>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "fchps/framework/model.hpp"

namespace fchps {

// A bad key or value: exit status 2 on the command line.
class SettingError : public ModelError {
 public:
  using ModelError::ModelError;
};

// Admissible numbers: both ends finite (a setting has bounds a domain expert
// would accept), each closed or open.
struct Range {
  double lo = 0, hi = 0;
  bool lo_open = false, hi_open = false;
  static Range closed(double lo, double hi) { return {lo, hi, false, false}; }
  static Range above(double lo, double hi) { return {lo, hi, true, false}; }  // (lo, hi]
  bool contains(double x) const;
  std::string text() const;  // "[0, 1]", "(0, 1e+06]"
};

// A value given for a key, before it is checked against the key's declaration.
struct Given {
  using Value = std::variant<std::string, double, bool, std::vector<double>, std::vector<std::string>>;
  Value value;
  std::string origin;    // where it was written: "systems/scenarios/sim1.toml:27" or "--set"
  bool text = false;     // command-line text, read by the kind of the key it is given for
  bool integer = false;  // a file's integer literal
};

// The values given to one run, in the order given; a later value for a key
// replaces the earlier one (the command line overrides the file). Every key
// that some declaration reads is marked used; the rest are refused by name.
class GivenValues {
 public:
  void give(const std::string& key, Given g);
  void give_text(const std::string& key, const std::string& text, const std::string& origin = "--set");
  const Given* find(const std::string& key) const;  // marks the key as used
  const Given* peek(const std::string& key) const;  // does not
  bool has(const std::string& key) const { return peek(key) != nullptr; }
  std::string origin(const std::string& key) const;  // "default" when not given
  void use(const std::string& key) const { used_.insert(key); }
  bool used(const std::string& key) const { return used_.count(key) > 0; }
  std::vector<std::string> keys() const;
  std::vector<std::string> unused() const;  // in the order given
  // Refuses every unused key, each with its origin and the nearest of `known`.
  void reject_unused(const std::vector<std::string>& known, const std::string& owner) const;

 private:
  std::vector<std::pair<std::string, Given>> values_;
  mutable std::set<std::string> used_;
};

enum class SettingKind { Real, Integer, Flag, Choice, Reals, Text, Texts };

struct SettingSpec {
  std::string key, unit, help;
  SettingKind kind = SettingKind::Real;
  Range range;                       // Real, Integer, and each element of Reals
  std::vector<std::string> choices;  // Choice
  std::size_t min_size = 0;          // Reals, Texts
};

// A declared setting and its value now, for listings.
struct SettingRow {
  SettingSpec spec;
  std::string value;   // as it would be written on the command line
  std::string origin;  // "default", a file position or "--set"
};

// One given value read as its key declares (SettingError naming the key, the
// value, the bounds and the origin).
double read_real(const SettingSpec& spec, const Given& g);
long read_integer(const SettingSpec& spec, const Given& g);
bool read_flag(const SettingSpec& spec, const Given& g);
std::size_t read_choice(const SettingSpec& spec, const Given& g);
std::vector<double> read_reals(const SettingSpec& spec, const Given& g);
std::string read_text(const SettingSpec& spec, const Given& g);
std::vector<std::string> read_texts(const SettingSpec& spec, const Given& g);

// The shortest text that reads back as v exactly (-0.2, not -0.20000000000000001).
std::string number_text(double v);
// A whole command-line text as a number: strtod, finite or not (the bounds
// decide), an underflow to a subnormal accepted. Empty optional: not a number.
bool parse_double(const std::string& text, double& out);

// What a check across several fields needs for its message.
class Where {
 public:
  Where(const GivenValues& given, std::string prefix) : given_(given), prefix_(std::move(prefix)) {}
  // "<origin>: '<prefix><key>' <why>" as a SettingError.
  [[noreturn]] void fail(const std::string& key, const std::string& why) const;

 private:
  const GivenValues& given_;
  std::string prefix_;
};

// The declared settings of a configuration struct C, each bound to a member.
template <class C>
class Fields {
 public:
  Fields& real(std::string key, double C::*m, std::string unit, Range r, std::string help) {
    SettingSpec s{std::move(key), std::move(unit), std::move(help), SettingKind::Real, r, {}, 0};
    return add(std::move(s), [m](C& c, const Given& g, const SettingSpec& sp) { c.*m = read_real(sp, g); },
               [m](const C& c) { return number_text(c.*m); });
  }
  template <class I>
  Fields& integer(std::string key, I C::*m, long lo, long hi, std::string help) {
    SettingSpec s{std::move(key), "1", std::move(help), SettingKind::Integer, Range::closed(double(lo), double(hi)), {}, 0};
    return add(std::move(s), [m](C& c, const Given& g, const SettingSpec& sp) { c.*m = static_cast<I>(read_integer(sp, g)); },
               [m](const C& c) { return std::to_string(static_cast<long long>(c.*m)); });
  }
  Fields& flag(std::string key, bool C::*m, std::string help) {
    SettingSpec s{std::move(key), "1", std::move(help), SettingKind::Flag, {}, {}, 0};
    return add(std::move(s), [m](C& c, const Given& g, const SettingSpec& sp) { c.*m = read_flag(sp, g); },
               [m](const C& c) { return std::string(c.*m ? "true" : "false"); });
  }
  // A named choice stored as an enum (or integer) index into `names`.
  template <class E>
  Fields& choice(std::string key, E C::*m, std::vector<std::string> names, std::string help) {
    SettingSpec s{std::move(key), "1", std::move(help), SettingKind::Choice, {}, names, 0};
    return add(std::move(s), [m](C& c, const Given& g, const SettingSpec& sp) { c.*m = static_cast<E>(read_choice(sp, g)); },
               [m, names](const C& c) {
                 const auto k = static_cast<std::size_t>(c.*m);
                 return k < names.size() ? names[k] : std::to_string(k);
               });
  }
  Fields& reals(std::string key, std::vector<double> C::*m, std::string unit, Range r, std::size_t min_size,
                std::string help) {
    SettingSpec s{std::move(key), std::move(unit), std::move(help), SettingKind::Reals, r, {}, min_size};
    return add(std::move(s), [m](C& c, const Given& g, const SettingSpec& sp) { c.*m = read_reals(sp, g); },
               [m](const C& c) {
                 std::string out;
                 for (double v : c.*m) {
                   if (!out.empty()) out += ',';
                   out += number_text(v);
                 }
                 return out;
               });
  }
  Fields& text(std::string key, std::string C::*m, std::string help) {
    SettingSpec s{std::move(key), "1", std::move(help), SettingKind::Text, {}, {}, 0};
    return add(std::move(s), [m](C& c, const Given& g, const SettingSpec& sp) { c.*m = read_text(sp, g); },
               [m](const C& c) { return c.*m; });
  }
  Fields& texts(std::string key, std::vector<std::string> C::*m, std::string help) {
    SettingSpec s{std::move(key), "1", std::move(help), SettingKind::Texts, {}, {}, 0};
    return add(std::move(s), [m](C& c, const Given& g, const SettingSpec& sp) { c.*m = read_texts(sp, g); },
               [m](const C& c) {
                 std::string out;
                 for (const auto& v : c.*m) out += (out.empty() ? "" : ",") + v;
                 return out;
               });
  }
  // The fields of a member struct under `prefix` ("ekf." + its keys).
  template <class N>
  Fields& nest(const std::string& prefix, N C::*m, const Fields<N>& inner) {
    for (const auto& f : inner.fields_) {
      SettingSpec s = f.spec;
      s.key = prefix + s.key;
      auto set = f.set;
      auto get = f.get;
      add(std::move(s), [m, set](C& c, const Given& g, const SettingSpec& sp) { set(c.*m, g, sp); },
          [m, get](const C& c) { return get(c.*m); });
    }
    for (const auto& check : inner.checks_)
      checks_.push_back([m, check, prefix](const C& c, const GivenValues& g, const std::string& outer) {
        check(c.*m, g, outer + prefix);
      });
    return *this;
  }
  // A condition across fields, run after reading (D_min < D_max): call
  // where.fail(key, why) to refuse, naming the key's origin.
  Fields& check(std::function<void(const C&, const Where&)> f) {
    checks_.push_back([f](const C& c, const GivenValues& g, const std::string& prefix) { f(c, Where(g, prefix)); });
    return *this;
  }

  std::vector<SettingSpec> specs(const std::string& prefix = "") const {
    std::vector<SettingSpec> out;
    for (const auto& f : fields_) {
      out.push_back(f.spec);
      out.back().key = prefix + f.spec.key;
    }
    return out;
  }
  // Reads every declared key given under `prefix` into c, then runs the checks.
  void read(const GivenValues& given, C& c, const std::string& prefix = "") const {
    for (const auto& f : fields_) {
      SettingSpec spec = f.spec;
      spec.key = prefix + spec.key;
      if (const Given* g = given.find(spec.key)) f.set(c, *g, spec);
    }
    for (const auto& check : checks_) check(c, given, prefix);
  }
  std::vector<SettingRow> rows(const C& c, const GivenValues& given, const std::string& prefix = "") const {
    std::vector<SettingRow> out;
    for (const auto& f : fields_) {
      SettingRow row{f.spec, f.get(c), given.origin(prefix + f.spec.key)};
      row.spec.key = prefix + f.spec.key;
      out.push_back(std::move(row));
    }
    return out;
  }

 private:
  template <class>
  friend class Fields;
  struct Field {
    SettingSpec spec;
    std::function<void(C&, const Given&, const SettingSpec&)> set;
    std::function<std::string(const C&)> get;
  };
  Fields& add(SettingSpec spec, std::function<void(C&, const Given&, const SettingSpec&)> set,
              std::function<std::string(const C&)> get);
  std::vector<Field> fields_;
  std::vector<std::function<void(const C&, const GivenValues&, const std::string&)>> checks_;
};

// A declaration mistake of the program (a duplicate key, infinite bounds): a logic error, not bad input.
void check_declaration(const SettingSpec& spec, const std::vector<std::string>& earlier_keys);

template <class C>
Fields<C>& Fields<C>::add(SettingSpec spec, std::function<void(C&, const Given&, const SettingSpec&)> set,
                          std::function<std::string(const C&)> get) {
  std::vector<std::string> keys;
  for (const auto& f : fields_) keys.push_back(f.spec.key);
  check_declaration(spec, keys);
  fields_.push_back({std::move(spec), std::move(set), std::move(get)});
  return *this;
}

}  // namespace fchps
