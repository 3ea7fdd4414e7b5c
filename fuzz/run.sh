#!/usr/bin/env bash
# One fuzz target for a while, on one core, under libFuzzer's memory limit (docs/reliability-table.md):
#
#     fuzz/run.sh TARGET SECONDS [libFuzzer options...]
#
# The corpus grows in fuzz/corpus/TARGET (git-ignored), seeded from fuzz/seeds/TARGET, the
# shipped objects/ (OBJ) and, when present, ../shared/objects-real (or $GRASPY_REAL_OBJECTS)
# files of the target's format, linked, not copied. A finding lands in fuzz/artifacts/TARGET/.
# Prints one line: target, seconds, executions, and whether it ran clean. With FUZZ_RECORD=1 the
# line is also appended to fuzz/runs.tsv, the record the docs' table sums.
set -euo pipefail
cd "$(dirname "$0")"
target=${1:?usage: fuzz/run.sh TARGET SECONDS [libFuzzer options]}
seconds=${2:?usage: fuzz/run.sh TARGET SECONDS [libFuzzer options]}
shift 2

# OBJ inputs are parsed three times (tobj, the plain reader whole and in chunks), so they are
# kept shorter than the binary formats' for throughput.
case "$target" in
    obj) max_len=8192 ;;
    stl | ply) max_len=32768 ;;
    clean) max_len=1024 ;;
    *) max_len=4096 ;;
esac

mkdir -p "corpus/$target"
dirs=("corpus/$target" "seeds/$target")
[ "$target" = obj ] && dirs+=("../objects")
real=${GRASPY_REAL_OBJECTS:-../../shared/objects-real}
if [ -d "$real" ] && [[ "$target" =~ ^(obj|stl|ply)$ ]]; then
    linked="corpus/$target-real"
    mkdir -p "$linked"
    for file in "$real"/*."$target"; do
        [ -e "$file" ] && ln -sfn "$(cd "$(dirname "$file")" && pwd)/$(basename "$file")" "$linked/$(basename "$file")"
    done
    dirs+=("$linked")
fi

log="fuzz-$target.log"
status=0
# -s none: no sanitizer (the readers are safe Rust apart from a documented UTF-8 shortcut), for
# throughput; -a: debug assertions and overflow checks on, so an overflow is a finding.
RUSTC_BOOTSTRAP=1 cargo fuzz run -s none -a "$target" "${dirs[@]}" -- \
    -max_total_time="$seconds" -rss_limit_mb=512 -malloc_limit_mb=512 -timeout=10 -max_len="$max_len" \
    -print_final_stats=1 "$@" >"$log" 2>&1 || status=$?
executions=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -n 1)
if [ "$status" != 0 ] && [ -z "$executions" ] && ! grep -q "^==[0-9]*== \|^INFO: Running with entropic" "$log"; then
    # The target did not build or libFuzzer never started: nothing was fuzzed, so nothing is
    # recorded (a build failure is not a finding).
    tail -n 20 "$log" >&2
    echo "$target: the fuzz target did not run (see fuzz/$log); nothing recorded" >&2
    exit "$status"
fi
result=$([ "$status" = 0 ] && echo clean || echo "finding (exit $status, see fuzz/$log and fuzz/artifacts/$target/)")
line="$(date -u +%Y-%m-%dT%H:%MZ)	$target	$seconds	${executions:-0}	$result"
echo "$line"
if [ "${FUZZ_RECORD:-0}" = 1 ]; then
    [ -f runs.tsv ] || printf 'date\ttarget\tseconds\texecutions\tresult\n' >runs.tsv
    echo "$line" >>runs.tsv
fi
exit "$status"
