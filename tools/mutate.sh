#!/bin/sh
# tools/mutate.sh — measures the test suite's strength: applies each mutation of
# tests/mutations/ (a small patch of product code, a real bug, with the tests that must catch it)
# to a scratch copy of this tree, builds incrementally, runs the named tests and prints caught /
# missed with the time each took. Exit status 0 only when every chosen mutation was caught and
# the named tests pass on the unmutated copy.
#
#   sh tools/mutate.sh              every mutation (134: about 25 minutes here)
#   sh tools/mutate.sh --quick      those marked "Quick: yes" (36; what CI runs: about 6 minutes)
#   sh tools/mutate.sh NAME...      the named ones (file names without .patch)
#   sh tools/mutate.sh --list       list them with their tests
# (POSIX sh with GNU coreutils, patch and CMake, as on Debian.)
#
# A mutation file is a header then an ordinary unified diff (git diff) against the tree:
#   Mutation: <the bug, one line>
#   Tests: <exact ctest names, space separated>
#   Quick: yes|no
# A mutation is "caught" when at least one named test fails before the time limit (three times
# their unmutated run, at least 60 s: a test that only catches a bug at its long timeout does not
# count), "missed" when they all pass, "timeout" when they hang, "broken" when the patch does not
# apply or the mutated tree does not build (the mutation needs updating). The scratch copy lives
# in build-mutate/ (NC_MUTATE_DIR) and is kept, so a second run only rebuilds what changed; each
# mutation's test output is kept in build-mutate/log/NAME.log.
set -eu
cd "$(dirname "$0")/.."
top=$(pwd)
work="${NC_MUTATE_DIR:-$top/build-mutate}"
src="$work/src"
bld="$work/build"
mdir="$top/tests/mutations"

quick=0
list=0
names=""
for a in "$@"; do
    case "$a" in
    --quick) quick=1 ;;
    --list) list=1 ;;
    -h | --help) sed -n '2,/^set -eu/p' "$0" | sed '$d; s/^# \{0,1\}//'; exit 0 ;;
    -*) echo "mutate: unknown option $a" >&2; exit 2 ;;
    *) names="$names $a" ;;
    esac
done

field() { sed -n "s/^$2:[[:space:]]*//p" "$1" | head -n 1 | tr -d '\r'; }
# The Quick: field's first word, which must be yes or no.
quick_of() {
    q=$(field "$1" Quick | awk '{ print $1 }')
    case "$q" in
    yes | no) echo "$q" ;;
    *) echo "mutate: $1: Quick: must be yes or no" >&2; exit 2 ;;
    esac
}

chosen=""
for f in "$mdir"/*.patch; do
    [ -e "$f" ] || continue
    n=$(basename "$f" .patch)
    if [ -n "$names" ]; then
        case " $names " in *" $n "*) ;; *) continue ;; esac
    fi
    q=$(quick_of "$f")
    if [ -z "$names" ] && [ "$quick" -eq 1 ] && [ "$q" != yes ]; then continue; fi
    [ -n "$(field "$f" Tests)" ] || { echo "mutate: $n has no Tests: line" >&2; exit 2; }
    chosen="$chosen $n"
done
for n in $names; do
    [ -f "$mdir/$n.patch" ] || { echo "mutate: no mutation $n" >&2; exit 2; }
done
[ -n "$chosen" ] || { echo "mutate: no mutations chosen" >&2; exit 2; }

if [ "$list" -eq 1 ]; then
    for n in $chosen; do
        f="$mdir/$n.patch"
        printf '%-40s %-5s %s\n' "$n" "$(quick_of "$f")" "$(field "$f" Tests)"
        printf '    %s\n' "$(field "$mdir/$n.patch" Mutation)"
    done
    exit 0
fi

now() { date +%s.%N; }
since() { awk -v a="$1" -v b="$(now)" 'BEGIN { printf "%.1f", b - a }'; }

# Files a mutation touches (its "+++ b/PATH" lines).
touched() { sed -n 's#^+++ b/\([^[:space:]]*\).*#\1#p' "$1"; }

# Bring the scratch copy to the tree's content. Only files whose content differs are copied,
# with a new mtime, so the build rebuilds exactly what changed (also after an interrupted run
# left a mutated file behind).
sync_tree() {
    mkdir -p "$src"
    git -C "$top" ls-files -co --exclude-standard >"$work/files"
    while IFS= read -r f; do
        [ -f "$top/$f" ] || continue
        if ! cmp -s "$top/$f" "$src/$f"; then
            mkdir -p "$src/$(dirname "$f")"
            cp "$top/$f" "$src/$f"
        fi
    done <"$work/files"
    # and files the tree no longer has go (the CMake files glob their sources)
    sort "$work/files" >"$work/files.sorted"
    (cd "$src" && find . \( -type f -o -type l \) ! -path './clients/web/test/node_modules*' |
        sed 's#^\./##' | sort) >"$work/have"
    comm -23 "$work/have" "$work/files.sorted" | while IFS= read -r f; do rm -f "$src/$f"; done
    # test-only npm packages (ignored by git) for the web-viewer tests
    nm=clients/web/test/node_modules
    if [ -d "$top/$nm" ] && [ ! -e "$src/$nm" ]; then
        ln -s "$top/$nm" "$src/$nm"
    fi
    # ../shared (API.md, which http_bad_requests checks against) beside the copy, as beside the tree
    if [ -d "$top/../shared" ] && [ ! -e "$work/shared" ]; then
        ln -s "$(cd "$top/.." && pwd)/shared" "$work/shared"
    fi
}

build() {
    cmake --build "$bld" -j"$(nproc)" >"$work/build.log" 2>&1
}

# Runs the named tests; sets $failed to the ones that failed. Returns 0 when they all passed,
# 1 when some failed, 124 on the time limit.
run_tests() { # limit_s tests...
    lim=$1
    shift
    re=$(printf '%s\n' "$@" | sed 's/[.]/\\./g' | paste -sd'|')
    rc=0
    timeout -k 10 "$lim" ctest --test-dir "$bld" -R "^($re)\$" -j2 --output-on-failure \
        --no-tests=error >"$work/test.log" 2>&1 || rc=$?
    failed=$(sed -n '/tests FAILED:/,$ s/^[[:space:]]*[0-9]* - \([^ ]*\) (.*)$/\1/p' \
        "$work/test.log" | paste -sd' ')
    [ "$rc" -eq 0 ] && return 0
    [ -n "$failed" ] && return 1 # a test failed, even if another then ran into the limit
    if [ "$rc" -eq 124 ] || [ "$rc" -eq 137 ]; then return 124; fi
    return 1
}

mkdir -p "$work"
# one run at a time per scratch copy
if ! mkdir "$work/lock" 2>/dev/null; then
    echo "mutate: $work is in use by another run (remove $work/lock if none is)" >&2
    exit 2
fi
trap 'rmdir "$work/lock" 2>/dev/null' EXIT
trap 'exit 130' INT TERM
rm -rf "$work/log"
mkdir -p "$work/log"
t0=$(now)
echo "mutate: syncing $src"
sync_tree
if [ ! -f "$bld/CMakeCache.txt" ]; then
    cmake -S "$src" -B "$bld" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DNC_WERROR=ON \
        >"$work/cmake.log" 2>&1 ||
        { cat "$work/cmake.log"; exit 1; }
fi
echo "mutate: building the unmutated copy"
build || { tail -n 40 "$work/build.log"; echo "mutate: the unmutated tree does not build"; exit 1; }
echo "mutate: built in $(since "$t0")s"

# Every name on a Tests: line must be a test of this tree.
ctest --test-dir "$bld" -N | sed -n 's/^ *Test *#[0-9]*: *//p' >"$work/known_tests"
for n in $chosen; do
    for t in $(field "$mdir/$n.patch" Tests); do
        grep -qxF "$t" "$work/known_tests" ||
            { echo "mutate: $n names no such test: $t" >&2; exit 2; }
    done
done

# Every named test must pass without a mutation, or a "caught" would mean nothing. Its time
# sets the limit of each mutated run.
all_tests=$(for n in $chosen; do field "$mdir/$n.patch" Tests; done | tr ' ' '\n' | sed '/^$/d' |
    sort -u)
echo "mutate: baseline run of" $all_tests
tb=$(now)
if ! run_tests 1800 $all_tests; then
    cat "$work/test.log"
    echo "mutate: the named tests fail on the unmutated tree: $failed"
    exit 1
fi
echo "mutate: baseline passed in $(since "$tb")s"
# per-test seconds of the unmutated run, for each mutation's time limit
sed -n 's/^.*Test *#[0-9]*: \([^ ]*\) .*Passed *\([0-9.]*\) sec.*$/\1 \2/p' "$work/test.log" \
    >"$work/base_times"

# Limit of a mutated run: three times its tests' unmutated seconds, at least 60 s.
limit_for() {
    printf '%s\n' "$@" | awk -v tf="$work/base_times" '
        BEGIN { while ((getline l < tf) > 0) { split(l, a, " "); t[a[1]] = a[2] } }
        { s += t[$1] }
        END { l = int(3 * s + 0.5); print (l < 60 ? 60 : l) }'
}

table="$work/table.txt"
: >"$table"
caught=0
bad=0
for n in $chosen; do
    f="$mdir/$n.patch"
    tests=$(field "$f" Tests)
    files=$(touched "$f")
    status=""
    by="-"
    secs="-"
    bsecs="-"
    popts="-p1 -s -F0 --batch --forward --no-backup-if-mismatch"
    # shellcheck disable=SC2086
    if ! (cd "$src" && patch $popts --dry-run <"$f" >/dev/null 2>&1); then
        status="broken (does not apply)"
    else
        # shellcheck disable=SC2086
        (cd "$src" && patch $popts <"$f" >/dev/null)
        tb=$(now)
        bok=1
        build || bok=0
        bsecs=$(since "$tb")
        if [ "$bok" -eq 0 ]; then
            status="broken (does not build)"
            tail -n 20 "$work/build.log" | sed 's/^/    /'
        else
            lim=$(limit_for $tests)
            ts=$(now)
            r=0
            run_tests "$lim" $tests || r=$?
            secs=$(since "$ts")
            cp "$work/test.log" "$work/log/$n.log"
            case "$r" in
            0) status="MISSED" ;;
            124) status="timeout" ;;
            *) status="caught"; by="$failed" ;;
            esac
        fi
        for p in $files; do cp "$top/$p" "$src/$p"; done # new mtime: rebuilt next time
    fi
    case "$status" in caught) caught=$((caught + 1)) ;; *) bad=$((bad + 1)) ;; esac
    printf '%-40s %-24s %-38s %6s %6s\n' "$n" "$status" "$by" "$secs" "$bsecs" | tee -a "$table"
done
# leave the scratch build as the tree is (the next run starts from a clean state)
build || true

echo
printf '%-40s %-24s %-38s %6s %6s\n' mutation result "caught by" "test s" "build s"
cat "$table"
total=$(since "$t0")
echo "mutate: $caught caught, $bad not caught of $((caught + bad)) mutations in ${total}s"
if [ "$quick" -eq 1 ] && awk -v t="$total" 'BEGIN { exit !(t > 600) }'; then
    echo "mutate: warning: --quick took over 10 minutes; mark fewer mutations Quick: yes"
fi
[ "$bad" -eq 0 ]
