#include "fchps/app/input_file.hpp"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <map>
#include <memory>
#include <optional>
#include <string_view>

#include <toml++/toml.h>

#include "fchps/framework/text.hpp"

namespace fchps {
namespace {

// toml++ 3.3.0 asks "is this non-ASCII code point whitespace?" through a table
// that ends in __builtin_unreachable for most code points (°, Ω, §, ...;
// upstream issues #190 and #295): undefined behaviour instead of a parse error.
// It asks wherever it expects whitespace or a separator, i.e. outside strings
// and comments, and inside a multi-line basic string on the character after a
// backslash and the first character after a line-ending backslash. TOML only
// allows non-ASCII in strings and comments anyway, so rejecting those
// positions before parsing costs valid documents (nearly) nothing.
//
// The same pass bounds what could make the parser recurse without limit (a
// header with tens of thousands of dotted parts overflows toml++'s stack):
// at most kMaxKeyParts dotted parts in a key or header, at most kMaxNesting
// nested arrays and inline tables. Files are read up to kMaxFileBytes.
constexpr int kMaxKeyParts = 64, kMaxNesting = 64;
constexpr std::size_t kMaxFileBytes = 8u << 20;

class AsciiCheck {
 public:
  AsciiCheck(std::string_view text, const std::string& source) : s_(text), source_(source) {}

  void run() {
    if (s_.starts_with("\xEF\xBB\xBF")) i_ = 3;  // a UTF-8 byte-order mark is allowed
    // Where keys are: from a line's start (outside any bracket), after '{',
    // and after ',' inside an inline table, up to '='; a [header] is a key too.
    bool key = true, header = false;
    int dots = 0;
    std::string open;  // the brackets around the current position, innermost last
    while (i_ < s_.size()) {
      const char c = s_[i_];
      if (c == '#') {
        while (i_ < s_.size() && s_[i_] != '\n') ++i_;
        continue;
      }
      if (c == '"' || c == '\'') {
        skip_string(c);
        continue;
      }
      if (non_ascii(c)) fail("non-ASCII character outside a string or comment");
      if (c == '\n') {
        ++line_;
        if (open.empty()) key = true, dots = 0;
      } else if (c == '=' && key) {
        key = false;
      } else if (c == '.' && key && ++dots >= kMaxKeyParts) {
        fail("a key or table header with more than 64 dotted parts");
      } else if (c == '[' || c == '{') {
        if (c == '[' && key && (open.empty() || header)) header = true;  // [header] or [[header]]
        else if (c == '{') key = true, dots = 0;
        open.push_back(c);
        if (open.size() > static_cast<std::size_t>(kMaxNesting)) fail("arrays or inline tables nested more than 64 deep");
      } else if ((c == ']' || c == '}') && !open.empty()) {
        open.pop_back();
        if (open.empty() && header) header = false, key = false;
      } else if (c == ',' && !open.empty() && open.back() == '{') {
        key = true, dots = 0;
      }
      ++i_;
    }
  }

 private:
  static bool non_ascii(char c) { return static_cast<unsigned char>(c) >= 0x80; }
  static bool blank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; }
  bool starts(char quote, std::size_t n) const {
    return s_.compare(i_, n, std::string(n, quote)) == 0;
  }
  [[noreturn]] void fail(const char* what) const {
    throw InputFileError(source_ + ":" + std::to_string(line_) + ": " + what);
  }

  // From the opening quote to just past the closing one. An unterminated
  // single-line string ends at the newline, so the lines after it are still
  // checked (toml++ rejects the document there, but must not get that far).
  void skip_string(char quote) {
    const bool multi = starts(quote, 3), basic = quote == '"';
    i_ += multi ? 3 : 1;
    while (i_ < s_.size()) {
      const char c = s_[i_];
      if (c == '\n') {
        if (!multi) return;
        ++line_;
        ++i_;
      } else if (basic && c == '\\') {
        ++i_;
        if (multi) {
          const std::size_t start = i_;
          while (i_ < s_.size() && blank(s_[i_])) {
            if (s_[i_] == '\n') ++line_;
            ++i_;
          }
          if (i_ < s_.size() && non_ascii(s_[i_]))
            fail("non-ASCII character right after a backslash in a multi-line string"
                 " (write it as a \\u escape)");
          if (i_ > start) continue;  // line-ending backslash: s_[i_] is plain content
        }
        if (i_ < s_.size() && s_[i_] != '\n') ++i_;  // the escaped character: \" does not close
      } else if (multi ? starts(quote, 3) : c == quote) {
        i_ += multi ? 3 : 1;
        // """a""""" closes on the first three; up to two more quotes are content.
        for (int k = 0; multi && k < 2 && i_ < s_.size() && s_[i_] == quote; ++k) ++i_;
        return;
      } else {
        ++i_;
      }
    }
  }

  std::string_view s_;
  const std::string& source_;
  std::size_t i_ = 0;
  int line_ = 1;
};

std::optional<double> as_number(const toml::node& node) {
  if (const auto* f = node.as_floating_point()) return f->get();
  if (const auto* i = node.as_integer()) return static_cast<double>(i->get());
  return std::nullopt;
}

// Tables (including inline ones) become dotted prefixes; everything else is a leaf.
// Tables (with their header lines, empty ones too) are recorded apart.
void flatten(const toml::table& table, const std::string& prefix,
             std::vector<std::pair<std::string, const toml::node*>>& out, std::map<std::string, int>& tables) {
  for (const auto& [name, node] : table) {
    const std::string key = prefix + std::string(name.str());
    if (const auto* sub = node.as_table()) {
      tables.emplace(key, static_cast<int>(sub->source().begin.line));
      flatten(*sub, key + ".", out, tables);
    } else {
      out.emplace_back(key, &node);
    }
  }
}

std::string suggestion(const std::string& name, const std::vector<std::string>& candidates) {
  std::vector<std::string> near = close_matches(name, candidates);
  if (near.empty()) return "";
  for (auto& n : near) n = "'" + n + "'";
  return "; did you mean " + join_names(near) + "?";
}

}  // namespace

InputFile InputFile::load(const std::string& path) {
  // stdio rather than iostreams: errno after fopen/fread is the reason to report.
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> file(std::fopen(path.c_str(), "rb"), &std::fclose);
  if (!file) throw InputFileError(path + ": cannot open scenario file: " + std::strerror(errno));
  std::string text;
  char buffer[4096];
  std::size_t n;
  while ((n = std::fread(buffer, 1, sizeof buffer, file.get())) > 0) {
    text.append(buffer, n);
    if (text.size() > kMaxFileBytes)
      throw InputFileError(path + ": larger than " + std::to_string(kMaxFileBytes >> 20) +
                           " MiB: not a scenario or model file");
  }
  if (std::ferror(file.get()))
    throw InputFileError(path + ": cannot read scenario file: " + std::strerror(errno));
  return parse(text, path);
}

InputFile InputFile::parse(const std::string& text, const std::string& source_name) {
  AsciiCheck(text, source_name).run();
  toml::table root;
  try {
    root = toml::parse(text, source_name);
  } catch (const toml::parse_error& e) {
    throw InputFileError(source_name + ":" + std::to_string(e.source().begin.line) + ":" +
                            std::to_string(e.source().begin.column) + ": " +
                            std::string(e.description()));
  }
  std::vector<std::pair<std::string, const toml::node*>> leaves;
  std::map<std::string, int> tables;
  flatten(root, "", leaves, tables);
  // toml++ tables are ordered by key; listings and messages follow the file.
  auto position = [](const auto& leaf) {
    const auto& begin = leaf.second->source().begin;
    return std::pair(begin.line, begin.column);
  };
  std::stable_sort(leaves.begin(), leaves.end(),
                   [&](const auto& a, const auto& b) { return position(a) < position(b); });
  InputFile file;
  file.source_ = source_name;
  file.tables_ = std::move(tables);
  for (const auto& [key, node] : leaves) {
    Value value;  // stays monostate for dates, mixed arrays, arrays of tables
    const bool integer = node->as_integer() != nullptr;
    if (auto x = as_number(*node)) {
      value = *x;
    } else if (const auto* s = node->as_string()) {
      value = std::string(s->get());
    } else if (const auto* b = node->as_boolean()) {
      value = b->get();
    } else if (const auto* array = node->as_array()) {
      std::vector<double> xs;
      std::vector<std::string> texts;
      Rows rows;
      for (const auto& element : *array) {
        if (auto x = as_number(element)) xs.push_back(*x);
        if (const auto* t = element.as_string()) texts.push_back(std::string(t->get()));
        if (const auto* inner = element.as_array()) {
          std::vector<std::string> row;
          for (const auto& cell : *inner)
            if (const auto* t = cell.as_string()) row.push_back(std::string(t->get()));
          if (row.size() == inner->size()) rows.emplace_back(std::move(row), static_cast<int>(element.source().begin.line));
        }
      }
      if (xs.size() == array->size()) value = std::move(xs);  // also the empty array
      else if (texts.size() == array->size()) value = std::move(texts);
      else if (rows.size() == array->size()) value = std::move(rows);
    }
    file.entries_.push_back(Entry{key, static_cast<int>(node->source().begin.line), std::move(value), integer});
  }
  return file;
}

const InputFile::Entry* InputFile::find(const std::string& key) const {
  for (const auto& e : entries_)
    if (e.key == key) return &e;
  return nullptr;
}

// The value of `key` if present (nullptr if absent); throws if it has another
// type. Marks the name as asked for either way.
template <class T>
const T* InputFile::get(const std::string& key, const char* what) const {
  asked_.insert(key);
  const Entry* e = find(key);
  if (!e) return nullptr;
  if (const T* value = std::get_if<T>(&e->value)) return value;
  throw InputFileError(at(e->line) + "'" + key + "' must be " + what);
}

std::string InputFile::at(int line) const {
  return source_ + ":" + std::to_string(line) + ": ";
}

bool InputFile::has(const std::string& key) const {
  if (tables_.count(key)) return true;
  const std::string prefix = key + ".";
  return std::any_of(entries_.begin(), entries_.end(),
                     [&](const Entry& e) { return e.key == key || e.key.starts_with(prefix); });
}

double InputFile::number(const std::string& key) const {
  if (const double* x = get<double>(key, "a number")) return *x;
  throw InputFileError(source_ + ": missing key '" + key + "'");
}

double InputFile::number(const std::string& key, double fallback) const {
  const double* x = get<double>(key, "a number");
  return x ? *x : fallback;
}

std::vector<double> InputFile::numbers(const std::string& key) const {
  if (const auto* xs = get<std::vector<double>>(key, "an array of numbers")) return *xs;
  throw InputFileError(source_ + ": missing key '" + key + "'");
}

std::vector<std::string> InputFile::texts(const std::string& key) const {
  asked_.insert(key);
  const Entry* e = find(key);
  if (!e) return {};
  if (const auto* t = std::get_if<std::vector<std::string>>(&e->value)) return *t;
  if (const auto* xs = std::get_if<std::vector<double>>(&e->value); xs && xs->empty()) return {};
  throw InputFileError(at(e->line) + "'" + key + "' must be an array of strings");
}

InputFile::Rows InputFile::text_rows(const std::string& key) const {
  asked_.insert(key);
  const Entry* e = find(key);
  if (!e) return {};
  if (const auto* rows = std::get_if<Rows>(&e->value)) return *rows;
  if (const auto* xs = std::get_if<std::vector<double>>(&e->value); xs && xs->empty()) return {};
  throw InputFileError(at(e->line) + "'" + key + "' must be an array of arrays of strings ([[\"a.p\", \"b.n\"], ...])");
}

void InputFile::give_to(GivenValues& given, const std::string& prefix, bool only_if_absent) const {
  for (const auto& e : entries_) {
    if (asked_.count(e.key)) continue;
    const std::string key = prefix + e.key;
    if (only_if_absent && given.has(key)) continue;
    Given g;
    g.origin = source_ + ":" + std::to_string(e.line);
    g.integer = e.integer;
    if (const double* x = std::get_if<double>(&e.value)) g.value = *x;
    else if (const auto* xs = std::get_if<std::vector<double>>(&e.value)) g.value = *xs;
    else if (const auto* t = std::get_if<std::string>(&e.value)) g.value = *t;
    else if (const bool* b = std::get_if<bool>(&e.value)) g.value = *b;
    else if (const auto* ts = std::get_if<std::vector<std::string>>(&e.value)) g.value = *ts;
    else throw InputFileError(at(e.line) + "'" + e.key + "' has a type no setting takes (dates, tables in arrays, mixed arrays)");
    given.give(key, std::move(g));
  }
}

std::string InputFile::text(const std::string& key, const std::string& fallback) const {
  const std::string* s = get<std::string>(key, "a string");
  return s ? *s : fallback;
}

bool InputFile::flag(const std::string& key, bool fallback) const {
  const bool* b = get<bool>(key, "true or false");
  return b ? *b : fallback;
}

int InputFile::line(const std::string& key) const {
  if (const Entry* e = find(key)) return e->line;
  if (const auto t = tables_.find(key); t != tables_.end() && t->second > 0) return t->second;
  const std::string prefix = key + ".";
  for (const auto& e : entries_)
    if (e.key.starts_with(prefix)) return e.line;
  return 0;
}

std::vector<std::string> InputFile::keys() const {
  std::vector<std::string> out;
  for (const auto& e : entries_) out.push_back(e.key);
  return out;
}

std::vector<std::pair<std::string, double>> InputFile::scalars() const {
  std::vector<std::pair<std::string, double>> out;
  for (const auto& e : entries_)
    if (const double* x = std::get_if<double>(&e.value)) out.emplace_back(e.key, *x);
  return out;
}

void InputFile::set(const std::string& key, double value) {
  for (auto& e : entries_) {
    if (e.key != key) continue;
    if (!std::holds_alternative<double>(e.value))
      throw InputFileError(at(e.line) + "cannot set '" + key + "': it is not a number");
    e.value = value;
    return;
  }
  std::vector<std::string> known;
  for (const auto& [name, x] : scalars()) known.push_back(name);
  throw InputFileError(source_ + ": cannot set unknown key '" + key + "'" +
                          suggestion(key, known));
}

void InputFile::reject_unused() const {
  const std::vector<std::string> known(asked_.begin(), asked_.end());
  std::string message;
  for (const auto& e : entries_) {
    if (asked_.count(e.key)) continue;
    if (!message.empty()) message += '\n';
    message += at(e.line) + "unknown key '" + e.key + "'" + suggestion(e.key, known);
  }
  if (!message.empty()) throw InputFileError(message);
}

}  // namespace fchps
