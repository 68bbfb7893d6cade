#!/usr/bin/env bash
# view_window_test.sh FACET_VIEW SUBJECT.glb
# The interactive viewer in a (virtual, xvfb-run) window: two sentences typed on stdin, English
# and Mandarin pinyin, are said one after the other, then "/quit" closes it once they have been
# said: it must exit 0, name both, render frames and stay open for the speech's duration.
set -euo pipefail
view="$1"; subject="$2"
log="$(printf 'Hello there.\ncmn: ni3 hao3\n/quit\n' | xvfb-run -a "$view" "$subject" --no-audio --weights)"
echo "$log"
grep -q 'saying "Hello there."' <<<"$log" || { echo "view_window_test: the English line was not said" >&2; exit 1; }
grep -q 'saying "ni3 hao3"' <<<"$log" || { echo "view_window_test: the Mandarin line was not said" >&2; exit 1; }
speech="$(sed -n 's/.*saying ".*" (\([0-9.]*\) s)/\1/p' <<<"$log" | awk '{ s += $1 } END { print s }')"
frames="$(sed -n 's/^facet-view: \([0-9]*\) frames in .*/\1/p' <<<"$log")"
seconds="$(sed -n 's/^facet-view: [0-9]* frames in \([0-9.]*\) s.*/\1/p' <<<"$log")"
[ -n "$frames" ] && [ "$frames" -ge 2 ] || { echo "view_window_test: no frames rendered" >&2; exit 1; }
# /quit waits for the sentences: the window stays open at least as long as they last.
awk -v t="$seconds" -v s="$speech" 'BEGIN { exit !(t + 0.01 >= s) }' ||
  { echo "view_window_test: closed after $seconds s, before $speech s of speech were said" >&2; exit 1; }
echo "view_window_test: OK ($frames frames in $seconds s, $speech s of speech)"
