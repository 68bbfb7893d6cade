#!/bin/sh
# quality_e2e: a small synthetic corpus -> facet-export --hold-out -> facet-eval --require-targets.
# Asserts the targets of issue 7 (docs/quality.md) on a corpus sized for CI and prints the scores.
# usage: run_quality_e2e.sh FACET_CORPUS FACET_EXPORT FACET_EVAL WORK_DIR
set -eu
corpus_tool=$1
export_tool=$2
eval_tool=$3
work=$4
sentences=${FACET_QUALITY_SENTENCES:-10}
held_out=${FACET_QUALITY_HELD_OUT:-2}
rm -rf "$work"
mkdir -p "$work"
echo "== facet-corpus synth --sentences $sentences"
"$corpus_tool" synth --out "$work/corpus" --sentences "$sentences"
echo "== facet-export --hold-out $held_out"
"$export_tool" "$work/corpus" -o "$work/subject.glb" --hold-out "$held_out"
echo "== facet-eval"
"$eval_tool" "$work/subject.glb" "$work/corpus" --held-out "$held_out" --json "$work/report.json" \
  --frame-step 2 --quiet --require-targets
