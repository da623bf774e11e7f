#include "fchps/framework/text.hpp"

#include <algorithm>
#include <numeric>

namespace fchps {

static std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  std::iota(row.begin(), row.end(), 0);
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

std::vector<std::string> close_matches(const std::string& name,
                                       const std::vector<std::string>& candidates,
                                       std::size_t limit) {
  if (name.size() > 200) return {};  // no key is that long: a mistake, and the distance would cost seconds
  std::vector<std::pair<std::size_t, std::string>> scored;
  for (const auto& c : candidates) {
    std::size_t d = edit_distance(name, c);
    // A candidate that ends with the given name ("R" for "r1.R") is close too.
    if (c.size() > name.size() && c.compare(c.size() - name.size(), name.size(), name) == 0 &&
        c[c.size() - name.size() - 1] == '.')
      d = std::min<std::size_t>(d, 1);
    // The same first and last parts with another path between ("battery.soc0" for "battery.cell.soc0").
    const auto first = name.find('.'), last = name.rfind('.');
    if (first != std::string::npos && c.find('.') == first && c.compare(0, first, name, 0, first) == 0 &&
        c.size() > name.size() - last && c.compare(c.size() - (name.size() - last), name.size() - last, name, last) == 0)
      d = std::min<std::size_t>(d, 2);
    if (d <= std::max<std::size_t>(2, name.size() / 3)) scored.emplace_back(d, c);
  }
  std::sort(scored.begin(), scored.end());
  std::vector<std::string> out;
  for (std::size_t k = 0; k < scored.size() && k < limit; ++k) out.push_back(scored[k].second);
  return out;
}

bool glob_match(const std::string& pattern, const std::string& text) {
  std::size_t p = 0, t = 0, star = std::string::npos, mark = 0;
  while (t < text.size()) {
    if (p < pattern.size() && (pattern[p] == '?' || pattern[p] == text[t])) {
      ++p;
      ++t;
    } else if (p < pattern.size() && pattern[p] == '*') {
      star = p++;
      mark = t;
    } else if (star != std::string::npos) {
      p = star + 1;
      t = ++mark;
    } else {
      return false;
    }
  }
  while (p < pattern.size() && pattern[p] == '*') ++p;
  return p == pattern.size();
}

std::string join_names(const std::vector<std::string>& names, std::size_t limit) {
  std::string out;
  for (std::size_t k = 0; k < names.size() && k < limit; ++k) {
    if (k) out += ", ";
    out += names[k];
  }
  if (names.size() > limit) out += ", ... (" + std::to_string(names.size() - limit) + " more)";
  return out;
}

std::string shell_quote(const std::string& text) {
  std::string q = "'";
  for (char ch : text) q += ch == '\'' ? std::string("'\\''") : std::string(1, ch);
  return q + "'";
}

// Built by appending: GCC 12 reports a false -Wrestrict for
// "literal" + std::string at -O2 (GCC bug 105329).
std::string numbered(const std::string& prefix, std::size_t k) {
  std::string out = prefix;
  out += std::to_string(k);
  return out;
}

}  // namespace fchps
