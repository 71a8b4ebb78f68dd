#!/bin/sh
# emovae dataset on Bandai-Namco-Research-Motiondataset-2 (its subset in shared/, beside the
# first data set): labels of another prefix and seven styles, counted exactly as SUBSET.md
# gives them (takes 001 and 002 of 10 contents x 7 styles: 140 motions, 22,005 frames); models
# conditioned on its styles train and generate, and refuse styles they do not have by name.
emovae="$1"
. "$(dirname "$0")/with_data_set.sh"
subset="$EMOVAE_DATA/../bandai-namco-2-subset"
[ -d "$subset/data" ] || { echo "no Bandai-Namco-2 subset beside the data set ($subset): skipped"; exit 77; }
"$emovae" dataset --data "$subset" >"$dir/out.txt" 2>&1 || { cat "$dir/out.txt"; echo "FAIL: emovae dataset"; exit 1; }
grep -q '^all: 140 motions / 22005 frames$' "$dir/out.txt" || { cat "$dir/out.txt"; echo "FAIL: the totals"; exit 1; }
for style in active elderly exhausted feminine masculine normal youthful; do
  grep -Eq "^\| $style +\| +20 \| +[0-9]+ \|$" "$dir/out.txt" || { cat "$dir/out.txt"; echo "FAIL: style $style"; exit 1; }
done
[ "$(grep -Ec '^\| [a-z-]+ +\| +14 \| +[0-9]+ \|$' "$dir/out.txt")" -eq 10 ] || { cat "$dir/out.txt"; echo "FAIL: 10 contents of 14 motions"; exit 1; }
# The style rows' frames add up to the total.
sum=$(awk -F'|' '/^\| (active|elderly|exhausted|feminine|masculine|normal|youthful) /{s+=$4} END{print s}' "$dir/out.txt")
[ "$sum" -eq 22005 ] || { echo "FAIL: the styles' frames add up to $sum"; exit 1; }
grep -q '^split: content set (normal) 20 motions' "$dir/out.txt" || { cat "$dir/out.txt"; echo "FAIL: the split"; exit 1; }
# The evaluator (all frames, no conditioning) trains on it; so does a style-transfer model,
# conditioned by default on all its styles but the neutral one, and stores them.
"$emovae" train-evaluator --backend cpu --data "$subset" --epochs 1 --out "$dir/evaluator.safetensors" >"$dir/ev.log" 2>&1 ||
  { cat "$dir/ev.log"; echo "FAIL: the evaluator on the second data set"; exit 1; }
grep -q '22005 pairs per epoch' "$dir/ev.log" || { cat "$dir/ev.log"; echo "FAIL: the evaluator's pairs"; exit 1; }
"$emovae" train --backend cpu --data "$subset" --epochs 1 --out "$dir/m.safetensors" >"$dir/train.log" 2>&1 ||
  { cat "$dir/train.log"; echo "FAIL: a style model on the second data set"; exit 1; }
grep -q 'conditioned on active, elderly, exhausted, feminine, masculine, youthful (neutral: normal)' "$dir/train.log" ||
  { cat "$dir/train.log"; echo "FAIL: the default styles"; exit 1; }
# Styled frames: the 120 takes that are not normal.
styled=$(awk -F'|' '/^\| (active|elderly|exhausted|feminine|masculine|youthful) /{s+=$4} END{print s}' "$dir/out.txt")
grep -q " $styled pairs per epoch" "$dir/train.log" || { cat "$dir/train.log"; echo "FAIL: not $styled pairs"; exit 1; }
grep -qF '\"styles\":[\"normal\",\"active\",\"elderly\",\"exhausted\",\"feminine\",\"masculine\",\"youthful\"]' "$dir/m.safetensors" ||
  { echo "FAIL: the checkpoint does not hold its styles"; exit 1; }
# A chosen subset of the styles; an unknown one is refused by name, and nothing is written.
"$emovae" train --backend cpu --data "$subset" --styles elderly,youthful --epochs 1 --out "$dir/two.safetensors" >"$dir/two.log" 2>&1 ||
  { cat "$dir/two.log"; echo "FAIL: --styles elderly,youthful"; exit 1; }
grep -q 'conditioned on elderly, youthful (neutral: normal)' "$dir/two.log" || { cat "$dir/two.log"; echo "FAIL: two styles"; exit 1; }
# Resumed, a model keeps its styles; told others, it is refused.
"$emovae" train --backend cpu --data "$subset" --resume "$dir/two.safetensors" --epochs 2 --out "$dir/two.safetensors" >"$dir/resume.log" 2>&1 ||
  { cat "$dir/resume.log"; echo "FAIL: resuming a model of two styles"; exit 1; }
if "$emovae" train --backend cpu --data "$subset" --styles elderly --resume "$dir/two.safetensors" --epochs 3 --out "$dir/two.safetensors" >"$dir/other.log" 2>&1; then
  echo "FAIL: a model resumed on other styles"; exit 1
fi
grep -q 'the model is conditioned on elderly, youthful (neutral: normal), the data on elderly: train a model on its own styles' "$dir/other.log" ||
  { cat "$dir/other.log"; echo "FAIL: unclear refusal of other styles"; exit 1; }
if "$emovae" train --backend cpu --data "$subset" --styles elderly,sad --epochs 1 --out "$dir/bad.safetensors" >"$dir/bad.log" 2>&1; then
  echo "FAIL: an unknown style trained"; exit 1
fi
grep -q "style 'sad' is not a style of the data set at $subset (cfg/style_label.txt: active, elderly, exhausted, feminine, masculine, normal, youthful)" "$dir/bad.log" ||
  { cat "$dir/bad.log"; echo "FAIL: unclear refusal of an unknown style"; exit 1; }
[ ! -e "$dir/bad.safetensors" ] || { echo "FAIL: a checkpoint was written"; exit 1; }
# Generation reads the style from the clip's name against the model's own styles; a style the
# model was not trained on is refused by name.
walk="$subset/data/dataset-2_walk_normal_001.bvh"
"$emovae" generate --backend cpu --model "$dir/two.safetensors" --content "$walk" \
  --style "$subset/data/dataset-2_run_elderly_001.bvh" --out "$dir/elderly.bvh" >"$dir/gen.log" 2>&1 ||
  { cat "$dir/gen.log"; echo "FAIL: generate with a Bandai-Namco-2 model"; exit 1; }
[ -s "$dir/elderly.bvh" ] || { echo "FAIL: no clip generated"; exit 1; }
for args in "--style $subset/data/dataset-2_run_active_001.bvh" "--style $subset/data/dataset-2_run_elderly_001.bvh --emotion sad"; do
  # shellcheck disable=SC2086
  if "$emovae" generate --backend cpu --model "$dir/two.safetensors" --content "$walk" $args --out "$dir/no.bvh" >"$dir/no.log" 2>&1; then
    echo "FAIL: generated a style the model lacks ($args)"; exit 1
  fi
  grep -Eq "style .active., which the model was not trained on: it is conditioned on elderly, youthful|unknown style .sad.: the model is conditioned on elderly, youthful" "$dir/no.log" ||
    { cat "$dir/no.log"; echo "FAIL: unclear refusal ($args)"; exit 1; }
done
[ ! -e "$dir/no.bvh" ] || { echo "FAIL: a refused clip was written"; exit 1; }
# A batch plan, watched over its content, and a perception survey that asks for the model's
# styles (with real takes of them as controls), its answers tabulated per style.
printf 'content,style\ndataset-2_walk_normal_001.bvh,dataset-2_run_elderly_002.bvh\ndataset-2_run_normal_001.bvh,dataset-2_walk_youthful_001.bvh\n' >"$dir/plan.csv"
"$emovae" generate --backend cpu --model "$dir/two.safetensors" --batch-plan "$dir/plan.csv" --clips-dir "$subset/data" \
  --out-dir "$dir/plan" >"$dir/plan.log" 2>&1 || { cat "$dir/plan.log"; echo "FAIL: a batch plan"; exit 1; }
grep -q ',elderly,0.3,' "$dir/plan/index.csv" && grep -q ',youthful,0.3,' "$dir/plan/index.csv" ||
  { cat "$dir/plan/index.csv"; echo "FAIL: the plan's styles"; exit 1; }
"$emovae" view --overlay --bvh "$walk" --bvh "$dir/elderly.bvh" --out "$dir/view.html" >"$dir/view.log" 2>&1 ||
  { cat "$dir/view.log"; echo "FAIL: view"; exit 1; }
"$emovae" survey --from "$dir/plan" --out "$dir/survey" --data "$subset" --styles elderly,youthful --clips 2 --controls 2 \
  >"$dir/survey.log" 2>&1 || { cat "$dir/survey.log"; echo "FAIL: survey"; exit 1; }
[ "$(cat "$dir/survey/styles.txt")" = "$(printf 'normal\nelderly\nyouthful')" ] ||
  { cat "$dir/survey/styles.txt"; echo "FAIL: the survey's styles"; exit 1; }
grep -q '"emotions":\["normal","elderly","youthful"\]' "$dir/survey/index.html" || { echo "FAIL: the page asks for other styles"; exit 1; }
[ "$(grep -c ',real,' "$dir/survey/manifest.csv")" -eq 2 ] || { cat "$dir/survey/manifest.csv"; echo "FAIL: two controls"; exit 1; }
# Or the styles read from the model that generated the clips.
"$emovae" survey --from "$dir/plan" --out "$dir/survey_m" --data "$subset" --model "$dir/two.safetensors" --clips 2 --controls 2 \
  >"$dir/survey_m.log" 2>&1 || { cat "$dir/survey_m.log"; echo "FAIL: survey --model"; exit 1; }
cmp "$dir/survey/styles.txt" "$dir/survey_m/styles.txt" || { echo "FAIL: the model's styles are not the survey's"; exit 1; }
printf 'participant,trial,clip,answer_emotion,still_content,seconds\np1,1,c001,elderly,yes,3.5\np1,2,c002,youthful,no,2\n' >"$dir/answers.csv"
"$emovae" survey-results --survey "$dir/survey" --data "$subset" "$dir/answers.csv" >"$dir/results.md" 2>&1 ||
  { cat "$dir/results.md"; echo "FAIL: survey-results"; exit 1; }
grep -Eq '^\| (generated|real) \| (elderly|youthful) \| ' "$dir/results.md" || { cat "$dir/results.md"; echo "FAIL: answers per style"; exit 1; }
printf 'participant,trial,clip,answer_emotion,still_content,seconds\np1,1,c001,sad,yes,3.5\n' >"$dir/bad_answers.csv"
if "$emovae" survey-results --survey "$dir/survey" "$dir/bad_answers.csv" >"$dir/bad_results.txt" 2>&1; then
  echo "FAIL: an answer outside the survey's styles was taken"; exit 1
fi
grep -q "bad_answers.csv:2: field answer_emotion: unknown style 'sad'" "$dir/bad_results.txt" ||
  { cat "$dir/bad_results.txt"; echo "FAIL: unclear refusal of an answer"; exit 1; }
echo "Bandai-Namco-2's subset: 140 motions / 22,005 frames, 7 styles x 20, 10 contents x 14; models train on its styles"
