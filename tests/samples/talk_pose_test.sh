#!/usr/bin/env bash
# talk_pose_test.sh FACET_TALK FACET_VIEW PNG_COMPARE SUBJECT.glb OUT_DIR
# facet-talk --pose "yaw0:yaw1" turns the head during the sentence:
#  - its first frame equals the first frame of the same sentence said without turning (yaw0 = 0);
#  - its last frame differs clearly from the last frame without turning;
#  - its last frame is the avatar at yaw1: it matches facet-view's GPU rendering of the same
#    sentence at the same time (frame F - 1 at (F - 1) / rate) with --yaw yaw1 (EGL surfaceless).
set -euo pipefail
talk="$1"; view="$2"; cmp="$3"; subject="$4"; out="$5"
rm -rf "$out"; mkdir -p "$out"
text="Mama made a big pie."
log="$("$talk" "$subject" --text "$text" --pose "0:-30" --size 320x240 -q -o "$out/turn")"
echo "$log"
"$talk" "$subject" --text "$text" --pose "0:0" --size 320x240 -q -o "$out/still" >/dev/null
frames="$(sed -n 's/.* \([0-9]*\) frames at .*/\1/p' <<<"$log")"
[ -n "$frames" ] && [ "$frames" -gt 5 ] || { echo "talk_pose_test: facet-talk reported no frame count" >&2; exit 1; }
last="$(printf 'frame_%05u.png' $((frames - 1)))"
"$cmp" "$out/turn/frame_00000.png" "$out/still/frame_00000.png" --max-mean-abs 0
"$cmp" "$out/turn/$last" "$out/still/$last" --min-mean-abs 3 --max-psnr 30
env -u DISPLAY -u WAYLAND_DISPLAY "$view" "$subject" --context egl --text "$text" --yaw -30 --size 320x240 \
  --frames "$frames" --screenshot "$out/view_last.png" -q
"$cmp" "$out/turn/$last" "$out/view_last.png" --min-psnr 45
echo "talk_pose_test: OK"
