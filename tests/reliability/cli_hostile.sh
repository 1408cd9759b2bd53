#!/usr/bin/env bash
# qrecover-sim under deliberate attack (issue 12): each case is one hole that was found, and
# checks that it now ends in a clear error naming the flag or the file, or in correct behaviour.
# Usage: cli_hostile.sh QRECOVER_SIM [CASE...]   (no CASE: all of them)
set -euo pipefail

sim="$1"
shift
work="$(mktemp -d "${TMPDIR:-/tmp}/qrecover-hostile-XXXXXX")"
background=""
cleanup() {
  if [[ -n "$background" ]]; then
    kill -KILL "$background" 2>/dev/null || true
    wait "$background" 2>/dev/null || true
  fi
  rm -rf "$work"
}
trap cleanup EXIT
failures=0

fail() {
  echo "FAIL: $*" >&2
  failures=$((failures + 1))
}

sum() { sha256sum <"$1"; }

# run_refused NAME EXPECTED_TEXT ARGS...: the command must exit non-zero and say EXPECTED_TEXT
# on stderr.
run_refused() {
  local name="$1" expected="$2"
  shift 2
  local status=0
  "$sim" "$@" >"$work/out" 2>"$work/err" || status=$?
  if [[ $status -eq 0 ]]; then
    fail "$name: exited 0 (expected a refusal naming '$expected'); stdout: $(head -c 300 "$work/out")"
    return 1
  fi
  if ! grep -qF -- "$expected" "$work/err"; then
    fail "$name: the error does not say '$expected': $(head -c 400 "$work/err")"
    return 1
  fi
  echo "ok   $name: $(head -c 200 "$work/err" | tr '\n' ' ')"
}

train_quick() {  # train_quick ARGS...: one short training run
  "$sim" train --config basic --episodes 1 --eval-every 0 --quiet --seed 1 "$@"
}

# Waits until FILE exists and holds text (a lock file gets its holder's pid).
wait_for_content() {
  local file="$1"
  for _ in $(seq 1 200); do
    if [[ -s "$file" ]]; then
      return 0
    fi
    sleep 0.05
  done
  return 1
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

cases=("$@")
if [[ ${#cases[@]} -eq 0 ]]; then
  cases=(4)
fi
for c in "${cases[@]}"; do
  "case_$c"
done

if ((failures > 0)); then
  echo "$failures check(s) failed" >&2
  exit 1
fi
