// Mutation fuzzing of the input files (issue 19; docs/reliability.md).
//
// Takes every shipped scenario file and model file, applies a few random
// mutations to each copy (byte and bit flips, deleted, duplicated, swapped and
// spliced lines, truncation, numbers replaced by extremes such as nan, inf,
// -1, 1e308, 1e-308 or huge integers, long strings, deep nesting, renamed
// keys and tables, control bytes and broken UTF-8) and puts every mutant
// through what `fchps info` does, in this process: prepare_run (the file, its
// keys and values, the build) and the assembly. A fraction of the accepted
// mutants also runs for a few milliseconds of simulated time.
//
// It fails (exit 1) when a refusal does not name the mutant file with a line
// (or the --set it came from), when anything but an error with a message
// escapes, when one input takes longer than --timeout-s (a hang: the program
// stops at once, naming the input), or when it crashes (the signal kills the
// program, after it has named the input). Each mutant is derived from
// (seed, index) alone, so `--seed S --only K` replays one of them.
//
//   fchps_fuzz [--seed S] [--files N] [--run-every K] [--timeout-s T] [--only K] [--keep DIR] [--verbose]
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <tuple>
#include <vector>

#include "fchps/app/run.hpp"

namespace fs = std::filesystem;
using namespace fchps;

namespace {

// ---------------------------------------------------------------- random numbers
// splitmix64: small, seedable, the same sequence on every platform.
struct Rng {
  uint64_t s;
  uint64_t next() {
    uint64_t z = (s += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  }
  std::size_t below(std::size_t n) { return n == 0 ? 0 : static_cast<std::size_t>(next() % n); }
  bool chance(double p) { return static_cast<double>(next() >> 11) * 0x1.0p-53 < p; }
  template <class T> const T& pick(const std::vector<T>& v) { return v[below(v.size())]; }
};

// ---------------------------------------------------------------- mutations
std::vector<std::string> split_lines(const std::string& text) {
  std::vector<std::string> lines;
  std::string line;
  std::istringstream in(text);
  while (std::getline(in, line)) lines.push_back(line);
  return lines;
}
std::string join_lines(const std::vector<std::string>& lines) {
  std::string out;
  for (const auto& l : lines) out += l + "\n";
  return out;
}

// Lines of the form `key = value` (not comments, not headers).
std::vector<std::size_t> assignment_lines(const std::vector<std::string>& lines) {
  std::vector<std::size_t> out;
  for (std::size_t k = 0; k < lines.size(); ++k) {
    const auto& l = lines[k];
    const auto eq = l.find('=');
    if (eq != std::string::npos && !l.empty() && l[0] != '#' && l[0] != '[') out.push_back(k);
  }
  return out;
}

const std::vector<std::string> kExtremes = {
    "nan", "+nan", "-nan", "inf", "-inf", "+inf", "-1", "0", "-0.0", "1e308", "-1e308", "1.7976931348623157e308",
    "1e-308", "4.9e-324", "-1e-308", "1e400", "-1e400", "9223372036854775807", "-9223372036854775808",
    "9223372036854775808", "99999999999999999999999999", "4294967296", "2147483648", "-2147483649", "0x7fffffff",
    "0o777", "0b101", "1_000_000", "1e9", "1e-9", "3.5", "-3.5", "1.", ".5", "1e", "--1", "\"12\"", "true", "[]",
    "[1e308, -1e308]", "[nan]", "{}", "\"\"", "1979-05-27T07:32:00Z"};

const std::vector<std::string> kOddBytes = {"\r", "\t", std::string(1, '\0'), "\x7f", "\xc3\x28", "\xe2\x82",
                                            "\xff\xfe", "\xef\xbb\xbf", "\xc3\xa9", "\\", "\"", "'", "'''", "\"\"\"",
                                            "#", "=", "[", "]", "{", "}", ",", "."};

// The length of a number starting at text[at] (digits, '_', '.', an
// exponent, a leading sign), 0 if none starts there. (std::regex recurses
// per character and overflows the stack on the long lines mutants have.)
std::size_t number_length(const std::string& text, std::size_t at) {
  auto digit = [&](std::size_t k) { return k < text.size() && std::isdigit(static_cast<unsigned char>(text[k])); };
  if (at > 0 && (std::isalnum(static_cast<unsigned char>(text[at - 1])) || text[at - 1] == '_' || text[at - 1] == '.'))
    return 0;  // inside a word or a number
  std::size_t k = at;
  if (k < text.size() && (text[k] == '-' || text[k] == '+')) ++k;
  if (!digit(k)) return 0;
  while (digit(k) || (k < text.size() && (text[k] == '_' || text[k] == '.'))) ++k;
  if (k < text.size() && (text[k] == 'e' || text[k] == 'E')) {
    std::size_t e = k + 1;
    if (e < text.size() && (text[e] == '-' || text[e] == '+')) ++e;
    if (digit(e)) {
      while (digit(e)) ++e;
      k = e;
    }
  }
  return k - at;
}

struct Mutator {
  Rng& rng;
  const std::vector<std::string>& corpus;  // all seed texts, for splicing
  std::vector<std::string> applied;

  std::string number_or_extreme() { return rng.pick(kExtremes); }

  std::string mutate(std::string text) {
    const int ops = 1 + static_cast<int>(rng.below(3));
    for (int k = 0; k < ops; ++k) text = once(std::move(text));
    return text;
  }

  std::string once(std::string text) {
    auto lines = split_lines(text);
    const auto assignments = assignment_lines(lines);
    switch (rng.below(16)) {
      case 0: {  // one byte replaced by any byte
        if (text.empty()) break;
        text[rng.below(text.size())] = static_cast<char>(rng.below(256));
        applied.push_back("byte");
        return text;
      }
      case 1: {  // one bit flipped
        if (text.empty()) break;
        text[rng.below(text.size())] ^= static_cast<char>(1 << rng.below(8));
        applied.push_back("bit");
        return text;
      }
      case 2: {  // a line deleted
        if (lines.empty()) break;
        lines.erase(lines.begin() + static_cast<long>(rng.below(lines.size())));
        applied.push_back("delete-line");
        return join_lines(lines);
      }
      case 3: {  // a line duplicated (a key or a table defined twice)
        if (lines.empty()) break;
        const std::size_t at = rng.below(lines.size());
        lines.insert(lines.begin() + static_cast<long>(rng.below(lines.size() + 1)), lines[at]);
        applied.push_back("duplicate-line");
        return join_lines(lines);
      }
      case 4: {  // two lines swapped (a key moves into another table)
        if (lines.size() < 2) break;
        std::swap(lines[rng.below(lines.size())], lines[rng.below(lines.size())]);
        applied.push_back("swap-lines");
        return join_lines(lines);
      }
      case 5: {  // truncated anywhere
        applied.push_back("truncate");
        return text.substr(0, rng.below(text.size() + 1));
      }
      case 6:
      case 7:
      case 8: {  // a number replaced by an extreme value
        std::vector<std::tuple<std::size_t, std::size_t, std::size_t>> spans;  // line, start, length
        for (std::size_t k : assignments)
          for (std::size_t at = lines[k].find('=') + 1; at < lines[k].size();) {
            const std::size_t n = number_length(lines[k], at);
            if (n > 0) spans.emplace_back(k, at, n);
            at += std::max<std::size_t>(n, 1);
          }
        if (spans.empty()) break;
        const auto [k, pos, n] = spans[rng.below(spans.size())];
        lines[k] = lines[k].substr(0, pos) + number_or_extreme() + lines[k].substr(pos + n);
        applied.push_back("extreme-number");
        return join_lines(lines);
      }
      case 9: {  // a value replaced by a long string (quoted or not)
        if (assignments.empty()) break;
        const std::size_t k = rng.pick(assignments);
        const std::size_t n = std::vector<std::size_t>{100, 5000, 300000}[rng.below(3)];
        const std::string filler(n, "ax9."[rng.below(4)]);
        lines[k] = lines[k].substr(0, lines[k].find('=') + 1) + (rng.chance(0.7) ? " \"" + filler + "\"" : " " + filler);
        applied.push_back("long-string");
        return join_lines(lines);
      }
      case 10: {  // a value nested deeply in arrays or inline tables
        if (assignments.empty()) break;
        const std::size_t k = rng.pick(assignments);
        const std::size_t depth = std::vector<std::size_t>{8, 63, 64, 65, 200, 20000}[rng.below(6)];
        std::string v;
        if (rng.chance(0.5)) {
          v = std::string(depth, '[') + "1" + std::string(depth, ']');
        } else {
          for (std::size_t d = 0; d < depth; ++d) v += "{a = ";
          v += "1";
          for (std::size_t d = 0; d < depth; ++d) v += "}";
        }
        lines[k] = lines[k].substr(0, lines[k].find('=') + 1) + " " + v;
        applied.push_back("deep-nesting");
        return join_lines(lines);
      }
      case 11: {  // a key renamed: another unit, no unit, a typo, a deeper or a very long name
        if (assignments.empty()) break;
        const std::size_t k = rng.pick(assignments);
        const auto eq = lines[k].find('=');
        std::string key = lines[k].substr(0, eq);
        while (!key.empty() && key.back() == ' ') key.pop_back();
        switch (rng.below(6)) {
          case 0: key += "_x"; break;
          case 1: key = key.substr(0, std::max<std::size_t>(1, key.rfind('_'))); break;
          case 2:
            if (!key.empty()) key[rng.below(key.size())] = "abz_.9"[rng.below(6)];
            break;
          case 3: key = "a." + key; break;
          case 4: {
            std::string deep;
            for (int d = 0; d < 70; ++d) deep += "k.";
            key = deep + key;
            break;
          }
          default: key += std::string(300, 'k'); break;
        }
        lines[k] = key + " " + lines[k].substr(eq);
        applied.push_back("rename-key");
        return join_lines(lines);
      }
      case 12: {  // a table header renamed, duplicated or broken
        std::vector<std::size_t> headers;
        for (std::size_t k = 0; k < lines.size(); ++k)
          if (!lines[k].empty() && lines[k][0] == '[') headers.push_back(k);
        if (headers.empty()) break;
        const std::size_t k = rng.pick(headers);
        switch (rng.below(4)) {
          case 0: lines[k] = "[" + lines[k] + "]"; break;  // [[x]]: an array of tables
          case 1: lines[k].insert(1, "x"); break;
          case 2: lines.insert(lines.begin() + static_cast<long>(rng.below(lines.size() + 1)), lines[k]); break;
          default: lines[k] = lines[k].substr(0, lines[k].size() - 1); break;  // no closing bracket
        }
        applied.push_back("table-header");
        return join_lines(lines);
      }
      case 13: {  // a line of another shipped file spliced in
        const auto other = split_lines(rng.pick(corpus));
        if (other.empty()) break;
        lines.insert(lines.begin() + static_cast<long>(rng.below(lines.size() + 1)), rng.pick(other));
        applied.push_back("splice");
        return join_lines(lines);
      }
      case 14: {  // a control byte, a quote or broken UTF-8 inserted
        text.insert(rng.below(text.size() + 1), rng.pick(kOddBytes));
        applied.push_back("odd-bytes");
        return text;
      }
      default: {  // a value's type changed: a string, a bool, an empty or mixed array
        if (assignments.empty()) break;
        const std::size_t k = rng.pick(assignments);
        static const std::vector<std::string> values = {"\"text\"", "true", "[]", "[\"a\", 1]", "{ x = 1 }", "",
                                                        "[[1, 2], [3]]", "\"1e3\"", "[1, 2, 3, 4, 5, 6, 7, 8, 9, 10]"};
        lines[k] = lines[k].substr(0, lines[k].find('=') + 1) + " " + rng.pick(values);
        applied.push_back("retype-value");
        return join_lines(lines);
      }
    }
    // The chosen mutation did not apply (an empty file): flip a byte of the end instead.
    text += static_cast<char>(rng.below(256));
    applied.push_back("append-byte");
    return text;
  }
};

// ---------------------------------------------------------------- guards
// What is being processed, for the crash and hang reports (a fixed buffer:
// the signal handler may only write it out).
char g_current[4096] = "";
std::atomic<int64_t> g_started_ms{-1};

int64_t now_ms() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

void on_crash(int sig) {
  const char head[] = "\nfchps_fuzz: CRASH (signal) on ";
  [[maybe_unused]] ssize_t n = write(2, head, sizeof head - 1);
  n = write(2, g_current, std::strlen(g_current));
  n = write(2, "\n", 1);
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}

void set_current(const std::string& what) {
  const std::size_t n = std::min(what.size(), sizeof g_current - 1);
  std::memcpy(g_current, what.data(), n);
  g_current[n] = '\0';
}

// ---------------------------------------------------------------- checks
struct Finding {
  std::string input, mutations, problem;
};

// A refusal must name the file it is about, with a line, or the --set.
bool names_its_origin(const std::string& message, const std::string& file) {
  if (message.find("--set") != std::string::npos) return true;
  const std::string name = fs::path(file).filename().string();
  for (std::size_t at = message.find(name); at != std::string::npos; at = message.find(name, at + 1)) {
    const std::size_t after = at + name.size();
    if (after + 1 < message.size() && message[after] == ':' && std::isdigit(static_cast<unsigned char>(message[after + 1])))
      return true;
  }
  return false;
}

struct Options {
  uint64_t seed = 19;
  long files = 2000;
  long run_every = 40;  // one accepted mutant in this many also runs briefly
  double timeout_s = 60;
  long only = -1;
  std::string keep;
  bool verbose = false;
};

Options parse(int argc, char** argv) {
  Options o;
  for (int k = 1; k < argc; ++k) {
    const std::string a = argv[k];
    auto value = [&]() -> std::string {
      if (k + 1 >= argc) {
        std::cerr << "fchps_fuzz: " << a << " needs a value\n";
        std::exit(2);
      }
      return argv[++k];
    };
    if (a == "--seed") o.seed = std::stoull(value());
    else if (a == "--files") o.files = std::stol(value());
    else if (a == "--run-every") o.run_every = std::stol(value());
    else if (a == "--timeout-s") o.timeout_s = std::stod(value());
    else if (a == "--only") o.only = std::stol(value());
    else if (a == "--keep") o.keep = value();
    else if (a == "--verbose") o.verbose = true;
    else {
      std::cerr << "usage: fchps_fuzz [--seed S] [--files N] [--run-every K] [--timeout-s T] [--only K] [--keep DIR] "
                   "[--verbose]\n";
      std::exit(2);
    }
  }
  return o;
}

std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

int main(int argc, char** argv) {
  const Options opt = parse(argc, argv);
  for (int sig : {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT}) std::signal(sig, on_crash);

  // The seeds: every shipped scenario and model file.
  std::vector<fs::path> seeds;
  for (const std::string& dir : {scenario_dir(), model_dir()})
    for (const auto& e : fs::directory_iterator(dir))
      if (e.path().extension() == ".toml") seeds.push_back(e.path());
  std::sort(seeds.begin(), seeds.end());
  std::vector<std::string> corpus;
  for (const auto& s : seeds) corpus.push_back(read_file(s));
  if (seeds.empty()) {
    std::cerr << "fchps_fuzz: no scenario or model files found\n";
    return 1;
  }

  const fs::path work = fs::temp_directory_path() / ("fchps_fuzz_" + std::to_string(opt.seed) + "_" +
                                                     std::to_string(static_cast<long>(getpid())));
  fs::create_directories(work);

  // The hang guard: one input taking longer than the limit ends the program.
  std::atomic<bool> done{false};
  std::thread watchdog([&] {
    while (!done) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
      const int64_t started = g_started_ms.load();
      if (started >= 0 && now_ms() - started > static_cast<int64_t>(opt.timeout_s * 1000)) {
        std::cerr << "\nfchps_fuzz: HANG: more than " << opt.timeout_s << " s on " << g_current << "\n";
        std::_Exit(3);
      }
    }
  });

  std::map<std::string, long> outcomes;
  std::vector<Finding> findings;
  long runs = 0;
  const auto t_begin = now_ms();
  for (long k = 0; k < opt.files; ++k) {
    if (opt.only >= 0 && k != opt.only) continue;
    Rng rng{opt.seed * 0x100000001B3ULL + static_cast<uint64_t>(k)};
    const std::size_t which = rng.below(seeds.size());
    Mutator m{rng, corpus, {}};
    const std::string text = m.mutate(corpus[which]);
    std::string mutations;
    for (const auto& a : m.applied) mutations += (mutations.empty() ? "" : "+") + a;
    const fs::path file = work / (seeds[which].stem().string() + "-" + std::to_string(k) + ".toml");
    std::ofstream(file, std::ios::binary) << text;
    const bool run = opt.run_every > 0 && rng.below(static_cast<std::size_t>(opt.run_every)) == 0;
    set_current(file.string() + " (seed " + std::to_string(opt.seed) + ", --only " + std::to_string(k) + ", from " +
                seeds[which].filename().string() + ", " + mutations + (run ? ", short run" : "") + ")");
    g_started_ms = now_ms();

    std::string outcome;
    try {
      if (run) {
        ++runs;
        RunRequest request{file.string(), {{"run.t_end_s", "0.02"}, {"run.output_interval_s", "0.01"}}, {}, ""};
        const RunOutcome o = run_scenario(request);
        outcome = "ran: " + o.status;
      } else {
        PreparedRun p = prepare_run({file.string(), {}, {}, ""});
        Assembly a = assemble(p);
        make_recorder(p, a, "");
        outcome = "accepted";
      }
    } catch (const std::exception& e) {
      const std::string message = e.what();
      outcome = "refused";
      if (!names_its_origin(message, file.string()))
        findings.push_back({file.string(), mutations, "a refusal that names no file:line or --set: " + message.substr(0, 600)});
    } catch (...) {
      outcome = "refused";
      findings.push_back({file.string(), mutations, "something that is no std::exception escaped"});
    }
    g_started_ms = -1;
    ++outcomes[outcome];
    if (opt.verbose) std::cout << k << " " << file.filename().string() << " " << mutations << ": " << outcome << "\n";
    // Keep only what is worth looking at.
    if (findings.empty() || findings.back().input != file.string()) fs::remove(file);
  }
  const double seconds = static_cast<double>(now_ms() - t_begin) / 1000.0;
  done = true;
  watchdog.join();

  std::cout << "fchps_fuzz: seed " << opt.seed << ", " << opt.files << " mutants of " << seeds.size()
            << " files in " << seconds << " s (" << runs << " short runs):";
  for (const auto& [what, count] : outcomes) std::cout << " " << what << " " << count << ";";
  std::cout << "\n";
  if (!findings.empty()) {
    const fs::path keep = opt.keep.empty() ? work : fs::path(opt.keep);
    fs::create_directories(keep);
    for (const auto& f : findings) {
      std::cout << "FINDING " << f.input << " [" << f.mutations << "]: " << f.problem << "\n";
      if (keep != work) fs::copy_file(f.input, keep / fs::path(f.input).filename(), fs::copy_options::overwrite_existing);
    }
    std::cout << findings.size() << " findings; the mutants are in " << keep.string() << "\n";
    return 1;
  }
  fs::remove_all(work);
  return 0;
}
