#include "fchps/framework/settings.hpp"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <stdexcept>

#include "fchps/framework/text.hpp"

namespace fchps {

// ---------------------------------------------------------------- Range
bool Range::contains(double x) const {
  if (!std::isfinite(x)) return false;
  if (lo_open ? !(x > lo) : !(x >= lo)) return false;
  if (hi_open ? !(x < hi) : !(x <= hi)) return false;
  return true;
}

std::string Range::text() const {
  return std::string(lo_open ? "(" : "[") + number_text(lo) + ", " + number_text(hi) + (hi_open ? ")" : "]");
}

// ---------------------------------------------------------------- GivenValues
void GivenValues::give(const std::string& key, Given g) {
  for (auto& [k, v] : values_)
    if (k == key) {
      v = std::move(g);
      return;
    }
  values_.emplace_back(key, std::move(g));
}

void GivenValues::give_text(const std::string& key, const std::string& text, const std::string& origin) {
  give(key, Given{text, origin, true, false});
}

const Given* GivenValues::peek(const std::string& key) const {
  for (const auto& [k, v] : values_)
    if (k == key) return &v;
  return nullptr;
}

const Given* GivenValues::find(const std::string& key) const {
  const Given* g = peek(key);
  if (g) used_.insert(key);
  return g;
}

std::string GivenValues::origin(const std::string& key) const {
  const Given* g = peek(key);
  return g ? g->origin : "default";
}

std::vector<std::string> GivenValues::keys() const {
  std::vector<std::string> out;
  for (const auto& [k, v] : values_) out.push_back(k);
  return out;
}

std::vector<std::string> GivenValues::unused() const {
  std::vector<std::string> out;
  for (const auto& [k, v] : values_)
    if (!used_.count(k)) out.push_back(k);
  return out;
}

void GivenValues::reject_unused(const std::vector<std::string>& known, const std::string& owner) const {
  std::string message;
  for (const auto& key : unused()) {
    if (!message.empty()) message += "\n";
    message += peek(key)->origin + ": unknown key '" + key + "' for " + owner;
    const auto near = close_matches(key, known);
    if (!near.empty()) message += "; did you mean " + join_names(near) + "?";
  }
  if (!message.empty()) throw SettingError(message);
}

// ---------------------------------------------------------------- reading
namespace {

std::string shown(const Given& g) {
  struct {
    std::string operator()(const std::string& s) const { return "'" + (s.size() > 60 ? s.substr(0, 60) + "..." : s) + "'"; }
    std::string operator()(double x) const { return number_text(x); }
    std::string operator()(bool b) const { return b ? "true" : "false"; }
    std::string operator()(const std::vector<double>&) const { return "an array of numbers"; }
    std::string operator()(const std::vector<std::string>&) const { return "an array of strings"; }
  } visitor;
  return std::visit(visitor, g.value);
}

[[noreturn]] void refuse(const SettingSpec& spec, const Given& g, const std::string& why) {
  std::string message = g.origin + ": '" + spec.key + "' " + why;
  if (!spec.help.empty()) message += " (" + spec.help + ")";
  throw SettingError(message);
}

std::string with_unit(const SettingSpec& spec) { return spec.unit.empty() || spec.unit == "1" ? "" : " " + spec.unit; }

double in_range(const SettingSpec& spec, const Given& g, double x) {
  if (!spec.range.contains(x))
    refuse(spec, g, "= " + number_text(x) + with_unit(spec) + " is outside " + spec.range.text() + with_unit(spec));
  return x;
}

const std::string* text_of(const Given& g) { return g.text ? std::get_if<std::string>(&g.value) : nullptr; }

}  // namespace

bool parse_double(const std::string& text, double& out) {
  if (text.empty() || text.size() > 64 || std::isspace(static_cast<unsigned char>(text[0]))) return false;
  errno = 0;
  char* end = nullptr;
  out = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size()) return false;
  return true;  // ERANGE: +-HUGE_VAL (refused by the bounds) or an underflow (accepted as is)
}

double read_real(const SettingSpec& spec, const Given& g) {
  double x = 0;
  if (const std::string* t = text_of(g)) {
    if (!parse_double(*t, x)) refuse(spec, g, "= '" + *t + "' is not a number");
  } else if (const double* d = std::get_if<double>(&g.value)) {
    x = *d;
  } else {
    refuse(spec, g, "must be a number, not " + shown(g));
  }
  return in_range(spec, g, x);
}

long read_integer(const SettingSpec& spec, const Given& g) {
  double x = 0;
  if (const std::string* t = text_of(g)) {
    if (!parse_double(*t, x)) refuse(spec, g, "= '" + *t + "' is not a whole number");
  } else if (const double* d = std::get_if<double>(&g.value)) {
    x = *d;
  } else {
    refuse(spec, g, "must be a whole number, not " + shown(g));
  }
  if (!std::isfinite(x) || x != std::floor(x))
    refuse(spec, g, "= " + number_text(x) + " is not a whole number");
  return static_cast<long>(in_range(spec, g, x));  // in range: a safe conversion
}

bool read_flag(const SettingSpec& spec, const Given& g) {
  if (const bool* b = std::get_if<bool>(&g.value)) return *b;
  if (const std::string* t = text_of(g)) {
    if (*t == "true" || *t == "1" || *t == "on" || *t == "yes") return true;
    if (*t == "false" || *t == "0" || *t == "off" || *t == "no") return false;
  }
  refuse(spec, g, "must be true or false, not " + shown(g));
}

std::size_t read_choice(const SettingSpec& spec, const Given& g) {
  if (const std::string* s = std::get_if<std::string>(&g.value)) {
    for (std::size_t k = 0; k < spec.choices.size(); ++k)
      if (spec.choices[k] == *s) return k;
    refuse(spec, g, "= " + shown(g) + " is not a known choice" + " (known: " + join_names(spec.choices, 20) + ")");
  }
  refuse(spec, g, "must be one of " + join_names(spec.choices, 20) + ", not " + shown(g));
}

std::vector<double> read_reals(const SettingSpec& spec, const Given& g) {
  std::vector<double> xs;
  if (const std::string* t = text_of(g)) {
    std::string item;
    std::istringstream in(*t);
    while (std::getline(in, item, ',')) {
      double x = 0;
      if (!parse_double(item, x)) refuse(spec, g, "has '" + item + "', which is not a number (write v1,v2,...)");
      xs.push_back(x);
    }
  } else if (const auto* v = std::get_if<std::vector<double>>(&g.value)) {
    xs = *v;
  } else if (const double* d = std::get_if<double>(&g.value)) {
    xs = {*d};
  } else {
    refuse(spec, g, "must be an array of numbers, not " + shown(g));
  }
  if (xs.size() < spec.min_size)
    refuse(spec, g, "needs at least " + std::to_string(spec.min_size) + " value" + (spec.min_size > 1 ? "s" : ""));
  for (std::size_t k = 0; k < xs.size(); ++k)
    if (!spec.range.contains(xs[k]))
      refuse(spec, g, numbered("[", k) + "] = " + number_text(xs[k]) + with_unit(spec) + " is outside " +
                          spec.range.text() + with_unit(spec));
  return xs;
}

std::string read_text(const SettingSpec& spec, const Given& g) {
  if (const std::string* s = std::get_if<std::string>(&g.value)) return *s;
  refuse(spec, g, "must be a string, not " + shown(g));
}

std::vector<std::string> read_texts(const SettingSpec& spec, const Given& g) {
  std::vector<std::string> out;
  if (const std::string* t = text_of(g)) {
    std::string item;
    std::istringstream in(*t);
    while (std::getline(in, item, ',')) out.push_back(item);
  } else if (const auto* v = std::get_if<std::vector<std::string>>(&g.value)) {
    out = *v;
  } else if (const auto* s = std::get_if<std::string>(&g.value)) {
    out = {*s};
  } else if (const auto* e = std::get_if<std::vector<double>>(&g.value); e && e->empty()) {
    // an empty TOML array has no element type
  } else {
    refuse(spec, g, "must be an array of strings, not " + shown(g));
  }
  if (out.size() < spec.min_size) refuse(spec, g, "needs at least " + std::to_string(spec.min_size) + " entries");
  return out;
}

std::string number_text(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buffer[64];
  const auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, v);  // shortest text that reads back as v
  return std::string(buffer, ec == std::errc() ? end : buffer);
}

void Where::fail(const std::string& key, const std::string& why) const {
  const std::string full = prefix_ + key;
  std::string origin = given_.origin(full);
  if (origin == "default" && !prefix_.empty()) {
    // The key kept its default and the mistake is in a key given with it
    // (a time_s of three entries against the default power_W): say where that was.
    for (const auto& k : given_.keys())
      if (k.rfind(prefix_, 0) == 0) {
        origin = given_.origin(k);
        throw SettingError(origin + ": '" + full + "' (its default) " + why + " ('" + k + "' is given here)");
      }
  }
  throw SettingError(origin + ": '" + full + "' " + why);
}

void check_declaration(const SettingSpec& spec, const std::vector<std::string>& earlier) {
  auto fail = [&](const std::string& why) { throw std::logic_error("setting '" + spec.key + "': " + why); };
  if (spec.key.empty()) fail("empty key");
  for (const auto& k : earlier)
    if (k == spec.key) fail("declared twice");
  const bool numeric = spec.kind == SettingKind::Real || spec.kind == SettingKind::Integer || spec.kind == SettingKind::Reals;
  if (numeric && !(std::isfinite(spec.range.lo) && std::isfinite(spec.range.hi) && spec.range.lo <= spec.range.hi))
    fail("needs finite bounds lo <= hi");
  if (spec.kind == SettingKind::Choice && spec.choices.empty()) fail("a choice needs names");
}

}  // namespace fchps
