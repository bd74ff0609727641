#!/bin/sh
# tools/format.sh — applies the committed .clang-format to every C source and header of the tree
# (clang-format 14, Debian's); `--check` changes nothing and fails, naming the files, when one is
# not formatted (tools/test.sh runs that). GLSL, Python and JS are not clang-formatted.
set -eu
cd "$(dirname "$0")/.."
files=$(git ls-files '*.c' '*.h')
if [ "${1:-}" = "--check" ]; then
    bad=""
    for f in $files; do
        clang-format --dry-run --Werror "$f" >/dev/null 2>&1 || bad="$bad $f"
    done
    if [ -n "$bad" ]; then
        echo "format: not clang-formatted (run sh tools/format.sh):$bad" >&2
        exit 1
    fi
    echo "format: $(echo "$files" | wc -l) C files formatted"
else
    # shellcheck disable=SC2086
    clang-format -i $files
fi
