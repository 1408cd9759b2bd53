#!/usr/bin/env bash
# qrecover-sim under deliberate attack (issue 12): each case is one hole that was found, and
# checks that it now ends in a clear error naming the flag or the file, or in correct behaviour.
# Usage: cli_hostile.sh QRECOVER_SIM [CASE...]   (no CASE: all of them)
set -euo pipefail

# shellcheck source=cli_support.sh
source "$(dirname "$0")/cli_support.sh"

# ---- 1. two outputs, or an input and an output, that are one file ----
case_1() {
  local table="$work/one.qtable"
  cp "$good" "$table"
  ln -f "$table" "$work/hard.csv"
  ln -sf "one.qtable" "$work/soft.csv"
  local before
  before="$(sum "$table")"
  local csv
  for csv in "$table" "$work/hard.csv" "$work/soft.csv" "$work/./one.qtable"; do
    run_refused "1 --trajectory-csv $(basename "$csv")" "is the same file as --qtable" \
      train --config basic --episodes 1 --qtable "$table" --trajectory-csv "$csv" || true
    grep -qF -- "--trajectory-csv" "$work/err" || fail "1: the error does not name --trajectory-csv"
  done
  [[ "$before" == "$(sum "$table")" ]] || fail "1: the table was modified"
  # Neither exists yet: still one file.
  run_refused "1 two new names for one file" "is the same file as --qtable" \
    train --config basic --episodes 1 --qtable "$work/new.qtable" --trajectory-csv \
    "$work/./new.qtable" || true
  [[ ! -e "$work/new.qtable" ]] || fail "1: a refused run created $work/new.qtable"
  run_refused "1 the CSV over the table's lock file" "lock file" \
    train --config basic --episodes 1 --qtable "$table" --trajectory-csv "$table.lock"
}

# ---- 2. a device node or a FIFO as an output ----
case_2() {
  train_quick --trajectory-csv /dev/null >/dev/null || fail "2: --trajectory-csv /dev/null failed"
  [[ -c /dev/null ]] || fail "2: /dev/null is no longer a character device"
  "$sim" experiment --seeds 1 --max-episodes 2 --no-pi --json-file /dev/null >/dev/null ||
    fail "2: --json-file /dev/null failed"
  [[ -c /dev/null ]] || fail "2: /dev/null is no longer a character device"
  run_refused "2 --trajectory-csv /dev/full" "--trajectory-csv" train --trajectory-csv /dev/full &&
    { grep -qF "is a character device" "$work/err" || fail "2: /dev/full: not said what it is"; }
  [[ -c /dev/full ]] || fail "2: /dev/full is no longer a character device"
  run_refused "2 --qtable /dev/null" "is a character device" train --qtable /dev/null
  [[ -c /dev/null ]] || fail "2: /dev/null is no longer a character device"
  if mknod "$work/node" c 1 7 2>/dev/null; then
    run_refused "2 a mknod node as --json-file" "is a character device" \
      experiment --seeds 1 --max-episodes 2 --no-pi --json-file "$work/node"
    [[ -c "$work/node" ]] || fail "2: the mknod node was replaced"
  else
    echo "note: mknod needs root; that check is skipped"
  fi
  mkfifo "$work/fifo"
  run_refused "2 a FIFO as --trajectory-csv" "is a FIFO" train --trajectory-csv "$work/fifo"
  [[ -p "$work/fifo" ]] || fail "2: the FIFO was replaced"
  # /dev/stdout is what the user meant: the CSV comes out on standard output.
  local out
  out="$(train_quick --trajectory-csv /dev/stdout | grep -c '^0,train,' || true)"
  ((out > 10)) || fail "2: --trajectory-csv /dev/stdout printed $out CSV rows"
  echo "ok   2: /dev/null and /dev/stdout written through ($out CSV rows on stdout)"
}

# ---- 3. a dangling symbolic link as --qtable is kept ----
case_3() {
  mkdir -p "$work/tables"
  ln -s "tables/robot.qtable" "$work/current.qtable"
  train_quick --qtable "$work/current.qtable" >/dev/null || fail "3: train through the link failed"
  [[ -L "$work/current.qtable" ]] || fail "3: the symbolic link was replaced by a file"
  "$sim" inspect "$work/tables/robot.qtable" >/dev/null || fail "3: the link's target is not a table"
  echo "ok   3: the link is kept, its target holds the table"
}

# ---- 7. a FIFO or a character device as the table: refused at once, no hang ----
case_7() {
  mkfifo "$work/table.fifo"
  local args
  for args in "inspect $work/table.fifo" "train --config basic --episodes 1 --qtable $work/table.fifo" \
    "inspect /dev/zero"; do
    local status=0
    # shellcheck disable=SC2086
    timeout 10 "$sim" $args >"$work/out" 2>"$work/err" || status=$?
    if [[ $status -eq 0 || $status -eq 124 ]]; then
      fail "7 $args: exit $status (0: accepted, 124: hung)"
    elif ! grep -qE "is a (FIFO|character device)" "$work/err"; then
      fail "7 $args: the error does not say what the file is: $(head -c 300 "$work/err")"
    else
      echo "ok   7 $args: $(head -c 160 "$work/err")"
    fi
  done
  [[ -p "$work/table.fifo" ]] || fail "7: the FIFO was replaced"
}

# ---- 9. numbers and lists in flags ----
case_9() {
  local bad=(
    "--episodes|train --episodes -18446744073709551614"
    "--seed|train --seed -1"
    "--seed|train --seed 18446744073709551616"
    "--seed|train --seed 0x10"
    "--episodes|train --episodes 010"
    "--episodes|train --episodes 0x10"
    "--max-steps|train --max-steps +5"
    "--seeds|experiment --seeds -1"
    "--threads|experiment --threads 4294967297"
    "--actions-deg-s|train --actions-deg-s 5,5,5"
    "--actions-deg-s|train --actions-deg-s 1,,2"
    "--actions-deg-s|train --actions-deg-s 1,2,"
    "--bin-edges-deg|train --bin-edges-deg ,1"
    "--bias-deg-s|train --bias-deg-s 0x1p3"
  )
  local entry
  for entry in "${bad[@]}"; do
    # shellcheck disable=SC2086
    run_refused "9 ${entry#*|}" "${entry%%|*}" ${entry#*|} || true
  done
  run_refused "9 --seed ''" "--seed" train --seed ""
  run_refused "9 --qtable ''" "--qtable" train --qtable ""
  run_refused "9 --trajectory-csv ''" "--trajectory-csv" train --trajectory-csv ""
  # A subnormal is a number; the largest seed is a seed.
  train_quick --bias-deg-s 1e-320 >/dev/null 2>"$work/err" ||
    fail "9: --bias-deg-s 1e-320 refused: $(cat "$work/err")"
  local a
  a="$("$sim" train --config basic --episodes 1 --quiet --seed 18446744073709551615 | tail -n 1)"
  [[ -n "$a" ]] || fail "9: --seed 18446744073709551615 failed"
  echo "ok   9: 1e-320 accepted, seeds up to 2^64-1 run"
}

# ---- 10. a counter at 2^64 - 1 in a table: refused, never wrapped ----
case_10() {
  local table="$work/counter.qtable"
  cp "$good" "$table"
  python3 - "$table" <<'PY'
import re, sys, zlib
path = sys.argv[1]
text = open(path).read()
text = re.sub(r"training_episodes: \d+", "training_episodes: 18446744073709551615", text)
body = text[: text.rindex("crc32: ")]
open(path, "w").write(body + "crc32: %08x\n" % zlib.crc32(body.encode()))
PY
  local before
  before="$(sum "$table")"
  run_refused "10 training_episodes 2^64-1" "too large" train --config basic --episodes 2 \
    --qtable "$table" && { grep -qF "$table" "$work/err" || fail "10: the error does not name $table"; }
  [[ "$before" == "$(sum "$table")" ]] || fail "10: the table was modified"
}

# ---- 5. a table no file can hold is refused before training ----
# (One argument holds at most 128 KiB, fewer than 40001 distinct turn rates, so the list must
# come as several arguments, as it could before: now refused before anything is trained. The
# rule itself, 40000 actions at most, is tested on the library: reliability.table_limits.)
case_5() {
  local chunks=()
  local i
  for ((i = 0; i < 4; i++)); do
    chunks+=("$(python3 -c "print(','.join(str(v / 100) for v in range($i * 14000 - 28000, $i * 14000 - 14000)))")")
  done
  local start=$SECONDS
  run_refused "5 56000 actions in 4 arguments" "arguments were not expected" \
    train --config basic --episodes 1 --qtable "$work/wide.qtable" --actions-deg-s "${chunks[@]}" ||
    true
  ((SECONDS - start < 5)) || fail "5: refused only after $((SECONDS - start)) s (after training?)"
  [[ ! -e "$work/wide.qtable" ]] || fail "5: a table was written"
}

# ---- 12. resuming with other hyperparameters says so ----
case_12() {
  local table="$work/notes.qtable"
  cp "$good" "$table"
  train_quick --qtable "$table" --gamma 0.9 --explorer least-visited >"$work/out" 2>&1 ||
    fail "12: train failed: $(cat "$work/out")"
  grep -qF "note: hyperparameter gamma was 0 in the file, is 0.9 now" "$work/out" ||
    fail "12: no note about gamma: $(head -c 400 "$work/out")"
  grep -qF "note: hyperparameter explorer was random in the file, is least-visited now" \
    "$work/out" || fail "12: no note about the explorer"
  echo "ok   12: $(grep -c '^note:' "$work/out") notes printed"
}

# ---- 13. outputs checked before training ----
case_13() {
  local long
  long="$work/$(printf 'n%.0s' {1..300}).csv"
  local start=$SECONDS
  run_refused "13 over-long --trajectory-csv" "File name too long" \
    train --config basic --episodes 100000 --trajectory-csv "$long" &&
    { grep -qF -- "--trajectory-csv" "$work/err" || fail "13: the flag is not named"; }
  ((SECONDS - start < 5)) || fail "13: refused only after $((SECONDS - start)) s"
  # A name near the limit is fine: its temporaries are cut to fit.
  train_quick --qtable "$work/$(printf 'n%.0s' {1..240}).qtable" >/dev/null ||
    fail "13: a 247-byte table name failed"
  if [[ $(id -u) -eq 0 ]] && mkdir -p "$work/full" && mount -t tmpfs -o size=64k tmpfs "$work/full" 2>/dev/null; then
    head -c 60000 /dev/zero >"$work/full/filler" 2>/dev/null || true
    start=$SECONDS
    run_refused "13 --qtable on a full disk" "No space left on device" \
      train --config basic --episodes 100000 --qtable "$work/full/robot.qtable" &&
      { grep -qF "nothing was written" "$work/err" ||
        fail "13: a missing file is not said to be untouched correctly: $(cat "$work/err")"; }
    grep -qF "existing file is unchanged" "$work/err" &&
      fail "13: 'the existing file is unchanged' said of a file that did not exist"
    ((SECONDS - start < 5)) || fail "13: the full disk was found only after $((SECONDS - start)) s"
    run_refused "13 --trajectory-csv on a full disk" "No space left on device" \
      train --config basic --episodes 100000 --trajectory-csv "$work/full/t.csv"
    umount "$work/full"
  else
    echo "note: mounting a small tmpfs needs root; the full-disk check is skipped"
  fi
}

# ---- 14. temporaries left by killed saves are removed under the lock ----
case_14() {
  local table="$work/stale.qtable"
  cp "$good" "$table"
  sleep 30 &
  local dead=$!
  kill -KILL "$dead"
  wait "$dead" 2>/dev/null || true
  printf 'partial' >"$work/.stale.qtable.tmp.$dead.0"
  printf 'partial' >"$work/.stale.qtable.tmp.$$.0"  # a live pid: left alone
  train_quick --qtable "$table" >"$work/out" 2>&1 || fail "14: train failed: $(cat "$work/out")"
  [[ ! -e "$work/.stale.qtable.tmp.$dead.0" ]] || fail "14: the stale temporary is still there"
  [[ -e "$work/.stale.qtable.tmp.$$.0" ]] || fail "14: a live process's temporary was removed"
  grep -qF "removed $work/.stale.qtable.tmp.$dead.0" "$work/out" ||
    fail "14: the removal is not reported: $(head -c 300 "$work/out")"
  echo "ok   14: $(grep '^removed' "$work/out")"
}

# ---- 8. settings that would exhaust memory or time: refused up front, naming the flag ----

# peak_kib ARGS...: runs $sim ARGS (stdout discarded) and prints its peak resident memory in KiB.
peak_kib() {
  python3 - "$sim" "$@" <<'PY'
import resource, subprocess, sys
r = subprocess.run(sys.argv[1:], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
if r.returncode != 0:
    sys.exit("exit %d: %s" % (r.returncode, r.stderr.decode(errors="replace")[:300]))
print(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)
PY
}

case_8() {
  local entry start
  for entry in \
    "--seeds|experiment --seeds 100000000" \
    "--eval-every|experiment --seeds 3000 --max-episodes 1000000 --eval-every 1" \
    "--period|train --period 1e-6 --trajectory-csv $work/t.csv" \
    "--period|train --period 1e-9" \
    "--period|train --period 0.0001" \
    "--trajectory-csv|train --episodes 1000000 --trajectory-csv $work/t.csv"; do
    start=$SECONDS
    # shellcheck disable=SC2086
    run_refused "8 ${entry#*|}" "${entry%%|*}" ${entry#*|} || true
    ((SECONDS - start < 5)) || fail "8 ${entry#*|}: refused only after $((SECONDS - start)) s"
  done
  [[ ! -e "$work/t.csv" ]] || fail "8: a CSV was written"
  # What a refused run would need, in the refusal.
  run_refused "8 --seeds 100000000 says what it needs" "MiB of results" experiment --seeds \
    100000000 || true
  if sanitized; then
    echo "skip 8 memory: a sanitizer build"
    return
  fi
  # Results memory per seed: counters and histograms for whole numbers, per seed only the
  # doubles exact medians need (20 bytes a seed here; every run's record and its job were 100).
  local run=(experiment --config basic --no-pi --threads 2 --max-episodes 1 --eval-every 1
    --episode-length 0.2 --pass-window-m 0.1 --seed 1 --json)
  local one many seeds=200000
  one="$(peak_kib "${run[@]}" --seeds 1)" || { fail "8 memory: --seeds 1 failed"; return; }
  many="$(peak_kib "${run[@]}" --seeds "$seeds")" || { fail "8 memory: --seeds $seeds failed"; return; }
  local per_seed=$(((many - one) * 1024 / seeds))
  if ((per_seed > 48)); then
    fail "8 memory: --seeds $seeds peaks $((many - one)) KiB above --seeds 1 ($per_seed bytes a seed, at most 48)"
  else
    echo "ok   8 memory: --seeds $seeds peaks $((many - one)) KiB above --seeds 1 ($per_seed bytes a seed)"
  fi
  # An out-of-memory says what was being kept, for which flag, and exits non-zero (ulimit -v:
  # 10^7 seeds keep about 200 MB, more than the limit allows; refused within a second).
  local status=0
  (
    ulimit -v 150000
    exec "$sim" experiment --config basic --no-pi --seeds 10000000 --max-episodes 1 --eval-every 1
  ) >"$work/out" 2>"$work/err" || status=$?
  if ((status == 0)); then
    fail "8 out of memory: exited 0 under ulimit -v 150000"
  elif ! grep -qF "out of memory while keeping the results of 10000000 seeds" "$work/err" ||
    ! grep -qF -- "--seeds 10000000" "$work/err"; then
    fail "8 out of memory: the error does not say what was kept for --seeds: $(head -c 300 "$work/err")"
  elif grep -qF "bad_alloc" "$work/err"; then
    fail "8 out of memory: a bare std::bad_alloc: $(head -c 300 "$work/err")"
  else
    echo "ok   8 out of memory: $(head -c 200 "$work/err")"
  fi
}

# ---- 4. two trainers on one table: the second refuses, naming the file and the holder ----
case_4() {
  local table="$work/locked.qtable"
  "$sim" train --qtable "$table" --config basic --episodes 1000000 --quiet --seed 2 \
    >/dev/null 2>&1 &
  background=$!
  if ! wait_for_content "$table.lock"; then
    fail "4: the first trainer never wrote $table.lock"
    return
  fi
  run_refused "4 second trainer" "$table" train --qtable "$table" --config basic --episodes 1 &&
    { grep -qF "pid $background" "$work/err" || fail "4: the holder's pid $background is not named"; }
  ln -s "locked.qtable" "$work/link.qtable"
  run_refused "4 second trainer through a symlink" "pid $background" train --qtable \
    "$work/link.qtable" --config basic --episodes 1
  kill -KILL "$background"
  wait "$background" 2>/dev/null || true
  background=""
  # The kill released the lock: the next run takes it and continues the table.
  local before
  before="$("$sim" inspect "$table" | sed -n 's/.*training episodes: *\([0-9]*\).*/\1/p')"
  train_quick --qtable "$table" >/dev/null || fail "4: train after the holder died failed"
  local after
  after="$("$sim" inspect "$table" | sed -n 's/.*training episodes: *\([0-9]*\).*/\1/p')"
  [[ "$after" == "$((before + 1))" ]] ||
    fail "4: training episodes went from $before to $after, expected $((before + 1))"
  echo "ok   4: after the holder's kill the table continues ($before -> $after episodes)"
}

if (($# == 0)); then
  set -- 1 2 3 4 5 7 8 9 10 12 13 14
fi
run_cases "$@"
