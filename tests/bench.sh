#!/bin/sh
# bench.sh - `make bench`: run every benchmark program from the repository
# root, one after the other (they time themselves; running them side by
# side would only make them disturb each other).  Figures only, no verdict.
status=0
for b in "$@"; do
    echo "== $(basename "$b")"
    "$b" || status=1
done
exit $status
