#!/bin/sh
# Runs every test binary in bin/tests (and the constrained-build tests in bin/embed/tests),
# one line per binary, then "N passed, N failed". Exit status 1 if any failed.
cd "$(dirname "$0")/.." || exit 2
passed=0
failed=0
for t in bin/tests/test_* bin/embed/tests/embed_*; do
    [ -x "$t" ] || continue
    start=$(date +%s.%N)
    if "$t" >"/tmp/hidi_test_$$.log" 2>&1; then
        status=PASS; passed=$((passed + 1))
    else
        status=FAIL; failed=$((failed + 1))
    fi
    secs=$(awk "BEGIN { print $(date +%s.%N) - $start }")
    printf '%s %s (%.1f s)\n' "$status" "$t" "$secs"
    [ "$status" = FAIL ] && sed 's/^/    /' "/tmp/hidi_test_$$.log" | tail -n 20
done
rm -f "/tmp/hidi_test_$$.log"
echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
