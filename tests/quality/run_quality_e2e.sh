#!/bin/sh
# quality_e2e_chain: a small synthetic corpus -> facet-export --hold-out -> facet-eval; writes
# WORK_DIR/report.json, which facet_quality_e2e_checks asserts (docs/quality.md), and, with the
# far side mirrored (--mirror), WORK_DIR/report_mirror.json, and planned with the class Gaussians
# (--planner gaussian), WORK_DIR/report_gaussian.json; the figures of the first run in WORK_DIR/figures.
# usage: run_quality_e2e.sh FACET_CORPUS FACET_EXPORT FACET_EVAL WORK_DIR
set -eu
corpus_tool=$1
export_tool=$2
eval_tool=$3
work=$4
sentences=${FACET_QUALITY_SENTENCES:-6}
held_out=${FACET_QUALITY_HELD_OUT:-1}
rm -rf "$work"
mkdir -p "$work"
echo "== facet-corpus synth --sentences $sentences --novel $held_out --novel-yaws -50,15,30,60"
"$corpus_tool" synth --out "$work/corpus" --sentences "$sentences" --novel "$held_out" --novel-yaws -50,15,30,60 --boards 6
echo "== facet-export --hold-out $held_out --dominance on"
# --dominance on: with 5 training utterances the validation split is a single one, too few to
# decide on; the checks compare the dominance model with the Gaussians on the held-out utterance.
"$export_tool" "$work/corpus" -o "$work/subject.glb" --hold-out "$held_out" --dominance on --quiet
echo "== facet-eval --held-out $held_out"
"$eval_tool" "$work/subject.glb" "$work/corpus" --held-out "$held_out" --json "$work/report.json" --frame-step 3 \
  --figures "$work/figures" --quiet
echo "== facet-eval --held-out $held_out --mirror"
"$eval_tool" "$work/subject.glb" "$work/corpus" --held-out "$held_out" --json "$work/report_mirror.json" --frame-step 3 \
  --mirror --quiet
echo "== facet-eval --held-out $held_out --planner gaussian"
"$eval_tool" "$work/subject.glb" "$work/corpus" --held-out "$held_out" --json "$work/report_gaussian.json" --frame-step 3 \
  --planner gaussian --quiet
