#include "fchps/framework/units.hpp"

#include <cctype>
#include <vector>

namespace fchps {

namespace {

bool digit(char c) { return std::isdigit(static_cast<unsigned char>(c)) != 0; }

// Factors of one side of the '/': split on spaces and multiplication dots
// (a dot between two digits is a decimal point and becomes 'p').
std::vector<std::string> factors(const std::string& side) {
  std::vector<std::string> out;
  std::string current;
  for (std::size_t k = 0; k < side.size(); ++k) {
    const char c = side[k];
    if (c == '(' || c == ')' || c == '^') continue;
    const bool decimal = c == '.' && k > 0 && k + 1 < side.size() && digit(side[k - 1]) && digit(side[k + 1]);
    if (decimal) {
      current += 'p';
    } else if (c == ' ' || c == '.' || c == '*') {
      if (!current.empty()) out.push_back(current);
      current.clear();
    } else {
      current += c;
    }
  }
  if (!current.empty()) out.push_back(current);
  return out;
}

std::string joined(const std::vector<std::string>& parts) {
  std::string out;
  for (const auto& p : parts) out += (out.empty() ? "" : "_") + p;
  return out;
}

}  // namespace

std::string unit_tag(const std::string& unit) {
  if (unit.empty() || unit == "1") return "";
  const auto slash = unit.find('/');
  const std::string num = joined(factors(unit.substr(0, slash)));
  if (slash == std::string::npos) return num;
  const std::string den = joined(factors(unit.substr(slash + 1)));
  return (num.empty() || num == "1" ? std::string() : num + "_") + "per_" + den;
}

std::string unit_key(const std::string& name, const std::string& unit) {
  const std::string tag = unit_tag(unit);
  return tag.empty() ? name : name + "_" + tag;
}

}  // namespace fchps
