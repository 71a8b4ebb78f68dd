#!/bin/sh
# emovae train, interrupted by SIGINT (as Ctrl-C sends it), then resumed; a resume that asks
# for another model is refused, naming the setting.
emovae="$1"
. "$(dirname "$0")/with_data_set.sh"
"$emovae" train --backend cpu --epochs 400 --batch 64 --out "$dir/m.safetensors" --log "$dir/loss.csv" \
  >"$dir/out.txt" 2>&1 &
pid=$!
# Interrupt mid-run, once at least one epoch is logged (however loaded the machine is).
for i in $(seq 1 600); do
  [ -f "$dir/loss.csv" ] && [ "$(wc -l <"$dir/loss.csv")" -ge 2 ] && break
  sleep 0.5
done
sleep 0.3
kill -INT $pid
wait $pid
rc=$?
cat "$dir/out.txt"
[ $rc -eq 0 ] || { echo "FAIL: exit code $rc after SIGINT"; exit 1; }
grep -q "interrupted at step" "$dir/out.txt" || { echo "FAIL: no interruption message"; exit 1; }
[ -f "$dir/m.safetensors" ] || { echo "FAIL: no checkpoint"; exit 1; }
ls "$dir" | grep -q tmp && { echo "FAIL: a temporary file was left"; exit 1; }
done_epochs=$(($(wc -l <"$dir/loss.csv") - 1))
"$emovae" train --backend cpu --epochs $((done_epochs + 1)) --batch 64 --resume "$dir/m.safetensors" \
  --out "$dir/m.safetensors" --log "$dir/loss.csv" || { echo "FAIL: resume"; exit 1; }
[ $(($(wc -l <"$dir/loss.csv") - 1)) -eq $((done_epochs + 1)) ] || { echo "FAIL: resumed log"; exit 1; }
"$emovae" train --backend cpu --epochs $((done_epochs + 2)) --variant paper --resume "$dir/m.safetensors" \
  --out "$dir/m.safetensors" >"$dir/other.txt" 2>&1 && { echo "FAIL: resumed as another variant"; exit 1; }
grep -q "the checkpoint's model has .*, the command line asks for" "$dir/other.txt" || { cat "$dir/other.txt"; echo "FAIL: the refusal does not name the setting"; exit 1; }
echo "interrupted after $done_epochs epochs, resumed to $((done_epochs + 1))"
