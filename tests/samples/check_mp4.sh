#!/usr/bin/env bash
# check_mp4.sh FILE.mp4 [SPEECH_SECONDS]
# Checks a facet-talk video with ffprobe: one H.264 yuv420p video stream and one AAC audio stream,
# video and audio durations within 0.1 s of each other and, when SPEECH_SECONDS is given, of the
# speech's duration. Prints the durations; exits 1 on any failure.
set -euo pipefail
file="${1:?usage: check_mp4.sh FILE.mp4 [SPEECH_SECONDS]}"
expect="${2:-}"
command -v ffprobe >/dev/null || { echo "check_mp4: ffprobe (ffmpeg) is not installed" >&2; exit 1; }
[ -s "$file" ] || { echo "check_mp4: $file is missing or empty" >&2; exit 1; }
probe() { ffprobe -v error -select_streams "$1" -show_entries "stream=$2" -of default=nw=1:nk=1 "$file"; }
vcodec="$(probe v:0 codec_name)"; vpix="$(probe v:0 pix_fmt)"; vdur="$(probe v:0 duration)"
acodec="$(probe a:0 codec_name)"; adur="$(probe a:0 duration)"
fail=0
[ "$vcodec" = h264 ] || { echo "check_mp4: video codec '$vcodec', expected h264" >&2; fail=1; }
[ "$vpix" = yuv420p ] || { echo "check_mp4: pixel format '$vpix', expected yuv420p" >&2; fail=1; }
[ "$acodec" = aac ] || { echo "check_mp4: audio codec '$acodec', expected aac" >&2; fail=1; }
within() { awk -v a="$1" -v b="$2" 'BEGIN { d = a - b; if (d < 0) d = -d; exit !(d <= 0.1) }'; }
if [ "$fail" = 0 ]; then
  within "$vdur" "$adur" || { echo "check_mp4: video ${vdur} s and audio ${adur} s differ by more than 0.1 s" >&2; fail=1; }
  if [ -n "$expect" ]; then
    within "$adur" "$expect" || { echo "check_mp4: audio ${adur} s, speech ${expect} s" >&2; fail=1; }
    within "$vdur" "$expect" || { echo "check_mp4: video ${vdur} s, speech ${expect} s" >&2; fail=1; }
  fi
fi
echo "check_mp4: $file video ${vcodec} ${vdur} s, audio ${acodec} ${adur} s${expect:+, speech ${expect} s}"
exit "$fail"
