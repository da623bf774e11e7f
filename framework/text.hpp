// Small text helpers for messages and name matching.
#pragma once

#include <string>
#include <vector>

namespace fchps {

// Up to `limit` candidates closest to `name` (edit distance), for
// "unknown parameter 'r1.Rr'; did you mean r1.R?" messages.
std::vector<std::string> close_matches(const std::string& name,
                                       const std::vector<std::string>& candidates,
                                       std::size_t limit = 3);
// Shell-style glob with * and ? (for choosing recorded variables).
bool glob_match(const std::string& pattern, const std::string& text);
// "a, b, c" with at most `limit` items and "... (N more)".
std::string join_names(const std::vector<std::string>& names, std::size_t limit = 8);
// prefix followed by k in decimal ("u", 2 -> "u2"), for numbered ports.
std::string numbered(const std::string& prefix, std::size_t k);
// 'text' quoted for a POSIX shell (for the plot commands the studies run).
std::string shell_quote(const std::string& text);

}  // namespace fchps
