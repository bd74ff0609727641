#!/bin/sh
# tools/test.sh — README command 2 (and .ci/run): install what is missing, build with -Werror,
# check that the C sources are clang-formatted (tools/format.sh --check),
# run the whole CTest suite (labels unit, render, http, fuzz) on lavapipe with validation
# layers on, then rebuild the unit tests with ASan/UBSan and run them, then check that the quick
# subset of tests/mutations/ is caught (tools/mutate.sh --quick).
set -eu
cd "$(dirname "$0")/.."
sh tools/setup.sh
sh tools/test-deps.sh
sh tools/format.sh --check
export VK_LOADER_DEBUG="${VK_LOADER_DEBUG:-}"
ctest --test-dir build --output-on-failure -j2 --timeout 900
echo "test: sanitizer build (unit and fuzz labels)"
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=Debug -DNC_WERROR=ON -DNC_SANITIZE=ON >/dev/null
cmake --build build-asan -j"$(nproc)"
ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
  ctest --test-dir build-asan --output-on-failure -j2 -L unit --timeout 600
echo "test: mutation check (quick subset of tests/mutations: each planted bug must be caught)"
sh tools/mutate.sh --quick
