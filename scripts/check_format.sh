#!/usr/bin/env bash
# Checks that every git-tracked C++ file (*.cpp, *.hpp) is formatted as the root .clang-format says.
# Changes nothing: exits non-zero and names each file and line that clang-format would change.
# To fix: git ls-files -z -- '*.cpp' '*.hpp' | xargs -0 clang-format -i
# The style is checked with Debian 12's clang-format 14 (scripts/setup.sh installs it); another version
# may format a few constructs differently.
set -euo pipefail
cd "$(dirname "$0")/.."
clang_format=${CLANG_FORMAT:-clang-format}
if ! command -v "$clang_format" > /dev/null; then
  echo "check_format: $clang_format not found (scripts/setup.sh installs Debian's clang-format)" >&2
  exit 1
fi
mapfile -d '' files < <(git ls-files -z -- '*.cpp' '*.hpp')
if ((${#files[@]} == 0)); then
  echo "check_format: no tracked *.cpp or *.hpp files (is this a git checkout?)" >&2
  exit 1
fi
if ! printf '%s\0' "${files[@]}" | xargs -0 "$clang_format" --dry-run -Werror; then
  echo "check_format: files above are not clang-formatted; fix with:" >&2
  echo "  git ls-files -z -- '*.cpp' '*.hpp' | xargs -0 $clang_format -i" >&2
  exit 1
fi
echo "check_format: ${#files[@]} files formatted ($("$clang_format" --version))"
