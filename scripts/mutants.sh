#!/usr/bin/env bash
# Mutation check: do the tests catch small, plausible bugs? Applies each patch of
# scripts/mutants/*.patch (a sign flip, a changed constant, a dropped term) to a scratch
# copy of this working tree, rebuilds only the targets the patch names, runs only the tests
# it names (each with a timeout), and reports whether some test failed ("killed") or all
# passed ("SURVIVED"). Not part of CI: about 20-40 min on 2 cores after the first build.
#
#   bash scripts/mutants.sh [PATCH...]      # default: every patch
#   MUTANTS_DIR=/tmp/headcast-mutants       # the scratch copy and its build (kept for reuse)
#   MUTANT_TEST_TIMEOUT=300                 # seconds per test
#
# Each patch starts with three header lines (git apply skips them):
#   mutant: what the bug is
#   targets: the CMake targets to rebuild
#   tests: a ctest -R regex of the tests that should catch it
# The scratch copy has its own build directory; with ccache and CCACHE_BASEDIR set to
# the copy, a later run recompiles only the files the patches touch. The baseline (no
# patch) must pass first, or every "kill" would mean nothing.
set -euo pipefail
cd "$(dirname "$0")/.."
REPO=$(pwd)
WORK=${MUTANTS_DIR:-/tmp/headcast-mutants}
TIMEOUT=${MUTANT_TEST_TIMEOUT:-300}
SRC=$WORK/src
BUILD=$SRC/build
LOG=$WORK/log
mkdir -p "$SRC" "$LOG"

patches=("$@")
if [ ${#patches[@]} -eq 0 ]; then patches=(scripts/mutants/*.patch); fi

# The scratch copy: the files of this working tree as they are now (committed or not,
# untracked ones that git does not ignore included). Only files whose contents differ
# are copied, with a fresh timestamp, so ninja rebuilds exactly what changed (an undone
# patch included). Files the tree no longer has are removed from the copy (a moved test
# would otherwise stay in its old folder's glob), except the copy's build folder and npm
# packages.
sync_tree() {
  git ls-files -z --cached --others --exclude-standard | python3 -c '
import os, shutil, sys
src, dst = sys.argv[1], sys.argv[2]
files = [f for f in sys.stdin.read().split("\0") if f]
keep = set(files)
for root, dirs, names in os.walk(dst):
    rel = os.path.relpath(root, dst)
    dirs[:] = [d for d in dirs if not (rel == "." and d == "build") and d not in ("node_modules", ".git")]
    for n in names:
        f = os.path.normpath(os.path.join(rel, n))
        if f not in keep:
            os.remove(os.path.join(root, n))
for f in files:
    a, b = os.path.join(src, f), os.path.join(dst, f)
    if not f or not os.path.isfile(a):
        continue
    if os.path.isfile(b) and os.path.getsize(a) == os.path.getsize(b):
        with open(a, "rb") as x, open(b, "rb") as y:
            if x.read() == y.read():
                continue
    os.makedirs(os.path.dirname(b), exist_ok=True)
    shutil.copyfile(a, b)  # a fresh timestamp: ninja sees the change
' "$REPO" "$SRC"
}

# Puts the files a patch touched back as they are in this working tree.
undo_patch() {
  sed -n 's|^+++ b/||p' "$1" | while read -r f; do cp "$REPO/$f" "$SRC/$f"; done
}

header() { sed -n "s/^$2: //p" "$1" | head -1; }

build() {  # targets...
  CCACHE_BASEDIR=$SRC cmake --build "$BUILD" -j "$(nproc)" --target "$@" >"$LOG/build.txt" 2>&1
}

run_tests() {  # regex -> 0 if all passed
  ctest --test-dir "$BUILD" -R "$1" -E '_NOT_BUILT' --timeout "$TIMEOUT" -j "$(nproc)" >"$LOG/ctest.txt" 2>&1
}

sync_tree
if [ ! -f "$BUILD/build.ninja" ]; then
  CCACHE_BASEDIR=$SRC cmake -S "$SRC" -B "$BUILD" -G Ninja -DCMAKE_BUILD_TYPE=Release \
    -DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache \
    -DHEADCAST_BUILD_BENCH=OFF -DHEADCAST_SHARED_DIR="$REPO/../shared" >"$LOG/cmake.txt"
fi

# Baseline: every target and test the patches name, unmutated.
all_targets=() all_tests=()
for p in "${patches[@]}"; do
  read -r -a t <<<"$(header "$p" targets)"
  all_targets+=("${t[@]}")
  all_tests+=("$(header "$p" tests)")
done
mapfile -t all_targets < <(printf '%s\n' "${all_targets[@]}" | sort -u)
baseline_regex=$(printf '%s\n' "${all_tests[@]}" | sort -u | paste -sd'|')
echo "baseline: building ${all_targets[*]}"
build "${all_targets[@]}" || { echo "baseline build failed: $LOG/build.txt"; exit 1; }
echo "baseline: running the tests of every mutant"
run_tests "$baseline_regex" || { echo "baseline tests fail: $LOG/ctest.txt"; exit 1; }

killed=0 survived=0 broken=0
survivors=()
for p in "${patches[@]}"; do
  name=$(basename "$p" .patch)
  read -r -a targets <<<"$(header "$p" targets)"
  tests=$(header "$p" tests)
  start=$SECONDS
  if ! git -C "$SRC" apply "$REPO/$p" 2>"$LOG/$name.apply.txt" &&
     ! (cd "$SRC" && patch -p1 --quiet <"$REPO/$p" >"$LOG/$name.apply.txt" 2>&1); then
    echo "  ?? $name: does not apply (see $LOG/$name.apply.txt)"
    broken=$((broken + 1))
    continue
  fi
  if ! build "${targets[@]}"; then
    result="killed (does not compile)"
    killed=$((killed + 1))
  elif run_tests "$tests"; then
    result="SURVIVED"
    survived=$((survived + 1))
    survivors+=("$name: $(header "$p" mutant)")
  else
    failed=$(grep -cE '\(Failed\)|\(Timeout\)|\(SEGFAULT\)|\(Subprocess aborted\)' "$LOG/ctest.txt" || true)
    result="killed by $failed test(s): $(grep -oE '[0-9]+ - [^ ]+ \((Failed|Timeout)' "$LOG/ctest.txt" | head -3 |
                                          sed 's/^[0-9]* - //; s/ (.*//' | paste -sd, -)"
    killed=$((killed + 1))
  fi
  cp "$LOG/ctest.txt" "$LOG/$name.ctest.txt"
  printf '  %-36s %s (%ds)\n' "$name" "$result" $((SECONDS - start))
  undo_patch "$p"
done

total=$((killed + survived))
echo
echo "mutants: $total run, $killed killed, $survived survived, $broken did not apply"
if [ "$total" -gt 0 ]; then echo "kill ratio: $((100 * killed / total)) %"; fi
for s in "${survivors[@]}"; do echo "  survived: $s"; done
# Restore the scratch build to the unmutated sources for the next run.
build "${all_targets[@]}" || true
[ "$survived" -eq 0 ]
