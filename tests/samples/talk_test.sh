#!/usr/bin/env bash
# talk_test.sh FACET_TALK SUBJECT.glb OUT_DIR CHECK_MP4
# facet-talk end to end: an English sentence turning the head into an mp4 whose video and audio
# durations match the speech within 0.1 s (check_mp4.sh), the same for a Mandarin sentence in
# pinyin, and a Mandarin sentence in Han characters and in tone-numbered pinyin as PNG folders (one PNG per frame, speech.wav, contact
# sheet).
set -euo pipefail
talk="$1"; subject="$2"; out="$3"; check="$4"
rm -rf "$out"; mkdir -p "$out"

log="$("$talk" "$subject" --text "Hello, my name is Facet." --pose "0:30" --size 320x240 -q -o "$out/hello.mp4")"
echo "$log"
speech="$(sed -n 's/.* \([0-9.]*\) s of speech.*/\1/p' <<<"$log")"
[ -n "$speech" ] || { echo "talk_test: facet-talk did not report the speech duration" >&2; exit 1; }
"$check" "$out/hello.mp4" "$speech"
[ -s "$out/hello_contact.png" ] || { echo "talk_test: no contact sheet" >&2; exit 1; }

# Mandarin as an mp4 too (tone-numbered pinyin), durations checked the same way; the mp4 goes
# into folders that do not exist yet (created, as for a PNG folder).
log="$("$talk" "$subject" --language cmn --text "ni3 hao3, wo3 hui4 shuo1 hua4." --pose "0:-25" --size 160x120 -q \
  -o "$out/new/folder/nihao.mp4")"
echo "$log"
speech="$(sed -n 's/.* \([0-9.]*\) s of speech.*/\1/p' <<<"$log")"
[ -n "$speech" ] || { echo "talk_test: facet-talk did not report the Mandarin speech duration" >&2; exit 1; }
"$check" "$out/new/folder/nihao.mp4" "$speech"

i=0
for text in "你好，我会说话。" "ni3 hao3, wo3 hui4 shuo1 hua4."; do
  i=$((i + 1)); dir="$out/cmn_$i"
  log="$("$talk" "$subject" --language cmn --text "$text" --pose "0:-25" -q -o "$dir")"
  echo "$log"
  frames="$(sed -n 's/.* \([0-9]*\) frames at .*/\1/p' <<<"$log")"
  count="$(find "$dir" -name 'frame_*.png' | wc -l)"
  [ "$count" = "$frames" ] && [ "$count" -gt 10 ] || { echo "talk_test: $count PNG frames, facet-talk reported $frames" >&2; exit 1; }
  [ -s "$dir/speech.wav" ] && [ -s "${dir}_contact.png" ] || { echo "talk_test: speech.wav or contact sheet missing" >&2; exit 1; }
done
echo "talk_test: OK"
