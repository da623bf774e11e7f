#!/usr/bin/env bash
# Rewrites the project's own includes to the one header prefix:
#   #include "framework/model.hpp"  ->  #include "fchps/framework/model.hpp"
# (likewise components/, systems/, app/) in every .hpp and .cpp file of the
# repository (tracked or new, not ignored). Idempotent: an include that has
# the prefix already is left as it is, so it can be run again after merging
# a branch written before it; files without such an include are not
# touched (no needless rebuild).
# Usage: scripts/prefix-includes.sh [root]   (default: this repository)
set -euo pipefail
root="${1:-$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)}"
cd "$root"
old='^([[:space:]]*#[[:space:]]*include[[:space:]]+")(framework|components|systems|app)/'
count=0
while IFS= read -r -d '' file; do
  if grep -qE "$old" "$file"; then
    sed -i -E "s@$old@\\1fchps/\\2/@" "$file"
    count=$((count + 1))
  fi
done < <(git ls-files -z --cached --others --exclude-standard -- '*.hpp' '*.cpp')
echo "prefix-includes: rewrote $count files"
