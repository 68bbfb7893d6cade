#!/usr/bin/env bash
# make_pictures.sh BIN_DIR SUBJECT.glb OUT_DIR
# Makes the samples' pictures (docs/images/samples-*.png) with the samples themselves:
#   samples-view.png          facet-view, mesh + layouts + weights overlays, yaw -20 (EGL)
#   samples-view-vs-cpu.png   facet-view's GPU frame | the CPU synthesizer's | |difference| x 16
#   samples-talk.png          facet-talk's contact sheet of an English sentence turning the head
#   samples-engine-loop.png   the weights the engine loop reads at four times, facet-view overlay
#   samples-far-side.png      facet-view at yaw -45, 0, 30, 45, 60: top the head as captured (the
#                             default), bottom --mirror (past 37 degrees the far side mirrored)
# BIN_DIR holds facet-view, facet-talk and check_view_vs_cpu (a build's bin/); ffmpeg tiles.
set -euo pipefail
bin="$1"; subject="$2"; out="$3"
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
lab="$here/../tests/samples/mama_papa.lab"
work="$(mktemp -d)"; trap 'rm -rf "$work"' EXIT
mkdir -p "$out"
view=(env -u DISPLAY -u WAYLAND_DISPLAY "$bin/facet-view" "$subject" --context egl -q)

"${view[@]}" --text "Mama made a big pie." --frames 14 --size 640x480 --yaw -20 --wireframe --layouts --weights \
  --screenshot "$out/samples-view.png"

env -u DISPLAY "$bin/check_view_vs_cpu" "$bin/facet-view" "$subject" "$work" egl >/dev/null
ffmpeg -loglevel error -y -i "$work/turned_gpu.png" -i "$work/turned_cpu.png" -filter_complex \
  "[0]format=gbrp[a];[1]format=gbrp[b];[a][b]blend=all_mode=difference,lutrgb=r='clip(val*16,0,255)':g='clip(val*16,0,255)':b='clip(val*16,0,255)'[d];[0][1][d]hstack=3" \
  -frames:v 1 "$out/samples-view-vs-cpu.png"

"$bin/facet-talk" "$subject" --text "Hello, my name is Facet." --pose "0:30" -q -o "$work/talk"
cp "$work/talk_contact.png" "$out/samples-talk.png"

for n in 10 22 34 46; do
  "${view[@]}" --lab "$lab" --frames "$n" --weights --screenshot "$work/lab_$n.png"
done
ffmpeg -loglevel error -y -i "$work/lab_10.png" -i "$work/lab_22.png" -i "$work/lab_34.png" -i "$work/lab_46.png" \
  -filter_complex "hstack=4" -frames:v 1 "$out/samples-engine-loop.png"
for m in 0 1; do
  for y in -45 0 30 45 60; do
    flag=(); [ "$m" = 1 ] && flag=(--mirror)
    "${view[@]}" --size 320x240 --yaw "$y" "${flag[@]}" --screenshot "$work/far_${m}_$y.png"
  done
  ffmpeg -loglevel error -y -i "$work/far_${m}_-45.png" -i "$work/far_${m}_0.png" -i "$work/far_${m}_30.png" \
    -i "$work/far_${m}_45.png" -i "$work/far_${m}_60.png" -filter_complex "hstack=5" -frames:v 1 "$work/far_row_$m.png"
done
ffmpeg -loglevel error -y -i "$work/far_row_0.png" -i "$work/far_row_1.png" -filter_complex "vstack=2" -frames:v 1 \
  "$out/samples-far-side.png"
ls -l "$out"/samples-*.png
