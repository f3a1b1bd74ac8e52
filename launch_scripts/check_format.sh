#!/usr/bin/env bash
# Checks that every C++ file of the tree is formatted by .clang-format (Debian's clang-format 14,
# the version CI pins: other versions format some constructs differently). Lists the files that
# differ and exits 1; `--fix` rewrites them instead.
#   bash launch_scripts/check_format.sh [--fix]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
format=clang-format-14
command -v "$format" >/dev/null || { echo "check_format.sh: $format is missing (apt-get install -y clang-format-14)" >&2; exit 2; }
if git rev-parse --is-inside-work-tree >/dev/null 2>&1; then
  # Tracked and new (not ignored) files that exist: a deleted file is not checked.
  mapfile -t files < <(git ls-files --cached --others --exclude-standard '*.cpp' '*.hpp' '*.h' |
                       while read -r f; do [ -f "$f" ] && echo "$f"; done | sort -u)
else  # an unpacked source tree
  mapfile -t files < <(find common components tools tests benchmarks examples -name '*.cpp' -o -name '*.hpp' -o -name '*.h')
fi
if [ "${1:-}" = "--fix" ]; then
  "$format" -i "${files[@]}"
  echo "check_format.sh: formatted ${#files[@]} files"
  exit 0
fi
bad=()
for f in "${files[@]}"; do
  "$format" --dry-run --Werror "$f" >/dev/null 2>&1 || bad+=("$f")
done
if [ ${#bad[@]} -gt 0 ]; then
  echo "check_format.sh: ${#bad[@]} of ${#files[@]} files are not formatted by .clang-format ($format):" >&2
  printf '  %s\n' "${bad[@]}" >&2
  echo "check_format.sh: fix with: bash launch_scripts/check_format.sh --fix" >&2
  exit 1
fi
echo "check_format.sh: ${#files[@]} files formatted"
