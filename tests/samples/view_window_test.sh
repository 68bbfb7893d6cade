#!/usr/bin/env bash
# view_window_test.sh FACET_VIEW SUBJECT.glb
# The interactive viewer in a (virtual, xvfb-run) window: two sentences typed on stdin, English
# and Mandarin pinyin, are said one after the other, then "/quit" closes it; it must exit 0 having
# rendered frames for both (at least the speech's duration at 10 frames/s).
set -euo pipefail
view="$1"; subject="$2"
log="$(printf 'Hello there.\ncmn: ni3 hao3\n/quit\n' | xvfb-run -a "$view" "$subject" --no-audio --weights)"
echo "$log"
grep -q 'saying "Hello there."' <<<"$log" || { echo "view_window_test: the English line was not said" >&2; exit 1; }
grep -q 'saying "ni3 hao3"' <<<"$log" || { echo "view_window_test: the Mandarin line was not said" >&2; exit 1; }
speech="$(sed -n 's/.*saying ".*" (\([0-9.]*\) s)/\1/p' <<<"$log" | awk '{ s += $1 } END { print s }')"
frames="$(sed -n 's/^facet-view: \([0-9]*\) frames in .*/\1/p' <<<"$log")"
[ -n "$frames" ] || { echo "view_window_test: no frame count" >&2; exit 1; }
awk -v f="$frames" -v s="$speech" 'BEGIN { exit !(f >= 10 * s) }' ||
  { echo "view_window_test: $frames frames for $speech s of speech" >&2; exit 1; }
echo "view_window_test: OK ($frames frames, $speech s of speech)"
