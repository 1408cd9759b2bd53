#!/usr/bin/env bash
# qrecover-sim under deliberate attack, round 2 (issue 23): each case is one hole that was found
# (numbered as in the issue) and checks that it now ends in correct behaviour or a clear error
# naming the flag or the file.
# Usage: cli_hostile2.sh QRECOVER_SIM [CASE...]   (no CASE: all of them)
set -euo pipefail

# shellcheck source=cli_support.sh
source "$(dirname "$0")/cli_support.sh"

# ---- 1. the --force-new backup named as another output ----
case_1() {
  local dir="$work/c1"
  mkdir -p "$dir/sub"
  cp "$good" "$dir/F"
  ln -s "F.bak" "$dir/link.csv"
  local before csv
  before="$(sum "$dir/F")"
  for csv in "$dir/F.bak" "$dir/./F.bak" "$dir/sub/../F.bak" "$dir/link.csv"; do
    run_refused "1 --trajectory-csv ${csv#"$dir"/}" "--force-new's backup" \
      train --config basic --episodes 1 --qtable "$dir/F" --force-new --trajectory-csv "$csv" ||
      true
    grep -qF -- "--trajectory-csv" "$work/err" || fail "1: the error does not name --trajectory-csv"
  done
  [[ "$before" == "$(sum "$dir/F")" ]] || fail "1: the table was modified"
  [[ ! -e "$dir/F.bak" ]] || fail "1: a refused run left F.bak"
  # The relative spelling from inside the folder, too.
  (cd "$dir" && "$sim" train --config basic --episodes 1 --qtable F --force-new \
    --trajectory-csv ./F.bak >/dev/null 2>&1) && fail "1: ./F.bak from the folder was accepted"
  # A CSV beside the backup is fine, and the backup is the old table.
  train_quick --qtable "$dir/F" --force-new --trajectory-csv "$dir/t.csv" >/dev/null ||
    fail "1: a run with a distinct CSV failed"
  [[ "$before" == "$(sum "$dir/F.bak")" ]] || fail "1: F.bak is not the old table"
  echo "ok   1: every spelling of the backup refused as --trajectory-csv; the backup kept"
}

# start_trainer DIR: a long training run on DIR/F in the background ($background), once it has
# saved F and written its pid into F.lock.
start_trainer() {
  "$sim" train --config basic --episodes 1000000 --eval-every 0 --quiet --seed 2 \
    --qtable "$1/F" >"$1/trainer.out" 2>"$1/trainer.err" &
  background=$!
  wait_for_content "$1/F" && wait_for_content "$1/F.lock" || fail "the trainer never saved $1/F"
}

# wait_trainer: sets $status to the background trainer's exit status; killed (137) if it runs
# on for a minute (on correct code it stops at its next save, after one episode).
wait_trainer() {
  status=0
  for _ in $(seq 1 600); do
    kill -0 "$background" 2>/dev/null || break
    sleep 0.1
  done
  kill -KILL "$background" 2>/dev/null || true
  wait "$background" || status=$?
  background=""
}

# ---- 2. the table swapped for a symbolic link while train runs ----
case_2() {
  local dir="$work/c2"
  mkdir -p "$dir"
  printf 'my decoy\n' >"$dir/decoy"
  local decoy
  decoy="$(sum "$dir/decoy")"
  start_trainer "$dir"
  ln -s decoy "$dir/F.sym"
  mv -T "$dir/F.sym" "$dir/F"
  wait_trainer
  [[ "$decoy" == "$(sum "$dir/decoy")" ]] || fail "2: the save wrote through the link into the decoy"
  [[ -L "$dir/F" ]] || fail "2: the link swapped in was replaced by the save"
  [[ "$status" == 1 ]] || fail "2: the trainer exited $status after the swap (expected 1)"
  grep -qF "$dir/F: was replaced by a symbolic link to 'decoy'" "$dir/trainer.err" ||
    fail "2: the error does not name F and the link: $(cat "$dir/trainer.err")"
  echo "ok   2: the swap refused ($(head -c 160 "$dir/trainer.err")), the decoy untouched"
  case_2_last_instant
}

# The same swap at the last instant of a save, right before its rename: made there by the
# LD_PRELOAD seam swap_preload.cpp (QRECOVER_SWAP_PRELOAD, set by ctest), so no timing decides.
case_2_last_instant() {
  if [[ -z "${QRECOVER_SWAP_PRELOAD:-}" ]]; then
    echo "SKIP 2 (last instant): QRECOVER_SWAP_PRELOAD is not set (ctest sets it)"
    return 0
  fi
  local dir="$work/c2b"
  mkdir -p "$dir"
  cp "$good" "$dir/F"
  printf 'my decoy\n' >"$dir/decoy"
  local decoy status=0 failed_before=$failures
  decoy="$(sum "$dir/decoy")"
  # An ASan build must be told that a preloaded library comes before its runtime.
  LD_PRELOAD="$QRECOVER_SWAP_PRELOAD" QRECOVER_SWAP_NAME=F QRECOVER_SWAP_TO=decoy \
    ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}verify_asan_link_order=0" \
    "$sim" train --config basic --episodes 3 --eval-every 0 --quiet --seed 1 --qtable "$dir/F" \
    >"$dir/out" 2>"$dir/err" || status=$?
  [[ "$status" == 1 ]] || fail "2 (last instant): train exited $status (expected 1)"
  grep -qF "$dir/F: was replaced by a symbolic link to 'decoy'" "$dir/err" ||
    fail "2 (last instant): the error does not name F and the link: $(head -c 400 "$dir/err")"
  [[ -L "$dir/F" && "$(readlink "$dir/F")" == decoy ]] ||
    fail "2 (last instant): the link swapped in was replaced"
  [[ "$decoy" == "$(sum "$dir/decoy")" ]] || fail "2 (last instant): the decoy was written"
  local left
  left="$(cd "$dir" && find . -mindepth 1 -name '.F.tmp.*' | wc -l)"
  [[ "$left" == 0 ]] || fail "2 (last instant): $left temporary file(s) left"
  ((failures == failed_before)) || return 0
  echo "ok   2 (last instant): refused ($(head -c 160 "$dir/err")), the link and the decoy kept"
}

# ---- 3. F.lock as a hard link to another file, or a file that is not a lock ----
case_3() {
  local dir="$work/c3"
  mkdir -p "$dir"
  cp "$good" "$dir/F"
  cp "$good" "$dir/F.bak"
  ln "$dir/F.bak" "$dir/F.lock"
  local before
  before="$(sum "$dir/F.bak")"
  run_refused "3 F.lock a hard link to F.bak" "has 2 names (hard links)" \
    train --config basic --episodes 1 --qtable "$dir/F" || true
  [[ "$before" == "$(sum "$dir/F.bak")" ]] || fail "3: F.bak was truncated through F.lock"
  rm "$dir/F.lock"
  printf 'my notes about F\n' >"$dir/F.lock"
  before="$(sum "$dir/F.lock")"
  run_refused "3 F.lock holding notes" "holds something other than a pid" \
    train --config basic --episodes 1 --qtable "$dir/F" || true
  [[ "$before" == "$(sum "$dir/F.lock")" ]] || fail "3: the notes in F.lock were overwritten"
}

# ---- 4. the stale-temporary cleanup removing files by name pattern ----
case_4() {
  local dir="$work/c4"
  mkdir -p "$dir"
  cp "$good" "$dir/F"
  (exit 0) &
  local dead=$!
  wait "$dead" || true
  printf 'notes\n' >"$dir/.F.tmp.4000000.my-notes"
  printf 'backup\n' >"$dir/.F.tmp.$dead.backup-of-F"
  printf 'other\n' >"$dir/other"
  ln -s other "$dir/.F.tmp.$dead.0"
  ln "$dir/other" "$dir/.F.tmp.$dead.1"
  printf 'half a table\n' >"$dir/.F.tmp.$dead.2"  # the one a killed save left
  train_quick --qtable "$dir/F" >"$dir/out" || fail "4: train failed"
  local kept
  for kept in ".F.tmp.4000000.my-notes" ".F.tmp.$dead.backup-of-F" ".F.tmp.$dead.0" \
    ".F.tmp.$dead.1" other; do
    [[ -e "$dir/$kept" || -L "$dir/$kept" ]] || fail "4: $kept was removed"
  done
  [[ ! -e "$dir/.F.tmp.$dead.2" ]] || fail "4: the stale temporary was not removed"
  [[ "$(grep -c '^removed ' "$dir/out")" == 1 ]] || fail "4: not one removal reported: $(cat "$dir/out")"
  # Two tables whose names share their first 200 bytes: the cleanup of one leaves the other's.
  local base
  base="$(printf 'a%.0s' $(seq 1 200))"
  cp "$good" "$dir/${base}1"
  local other_prefix
  other_prefix="$(python3 -c 'import sys, zlib; n = sys.argv[1]; print(".%s~%08x.tmp." % (n[:191], zlib.crc32(n.encode())))' "${base}2")"
  printf 'half\n' >"$dir/${other_prefix}$dead.0"
  printf 'half\n' >"$dir/.${base}.tmp.$dead.0"  # the old, shared prefix
  train_quick --qtable "$dir/${base}1" >/dev/null || fail "4: train on a 201-byte name failed"
  [[ -e "$dir/${other_prefix}$dead.0" ]] || fail "4: the other long name's temporary was removed"
  [[ -e "$dir/.${base}.tmp.$dead.0" ]] || fail "4: a temporary of the shared 200-byte prefix was removed"
  echo "ok   4: only the killed save's temporary removed; names, links, hard links, long names kept"
}

# ---- 5. F.lock removed while a trainer holds it ----
case_5() {
  local dir="$work/c5"
  mkdir -p "$dir"
  start_trainer "$dir"
  rm "$dir/F.lock"
  # The holder stops at its next save, whoever takes the new lock (waited for first, so that
  # the second trainer below never meets one of its saves).
  wait_trainer
  [[ "$status" == 1 ]] || fail "5: the first trainer exited $status (expected 1: its lock is gone)"
  grep -qF "was removed or replaced while this program held it" "$dir/trainer.err" ||
    fail "5: the first trainer does not say its lock is gone: $(cat "$dir/trainer.err")"
  "$sim" inspect "$dir/F" >/dev/null || fail "5: F does not load"
  train_quick --qtable "$dir/F" >/dev/null 2>"$dir/second.err" ||
    fail "5: the second trainer failed: $(cat "$dir/second.err")"
  echo "ok   5: the holder of a removed lock stops at its next save: $(head -c 160 "$dir/trainer.err")"
}

# ---- 6. root trains a table another user owns ----
case_6() {
  if [[ "$(id -u)" != 0 ]]; then
    echo "note: 6 needs root (chown); skipped"
    return 0
  fi
  local dir="$work/c6"
  mkdir -p "$dir"
  cp "$good" "$dir/F"
  chown 65534:65534 "$dir/F"
  chmod 6640 "$dir/F"
  train_quick --qtable "$dir/F" >/dev/null || fail "6: train failed"
  local now
  now="$(stat -c '%u:%g %a' "$dir/F")"
  [[ "$now" == "65534:65534 640" ]] ||
    fail "6: after the save F is $now (expected 65534:65534 640: owner kept, setuid/setgid dropped)"
  cp "$good" "$dir/G"
  chown 65534:65534 "$dir/G"
  train_quick --qtable "$dir/G" --force-new >/dev/null || fail "6: train --force-new failed"
  now="$(stat -c '%u:%g' "$dir/G.bak")"
  [[ "$now" == "65534:65534" ]] || fail "6: the backup is $now (expected 65534:65534)"
  echo "ok   6: another user's table keeps its owner, group and mode (less setuid/setgid): $now"
}

# ---- 7. a file size limit (ulimit -f, SIGXFSZ) ----
case_7() {
  local dir="$work/c7"
  mkdir -p "$dir"
  # 15 episodes make about 115 KiB of CSV, past a 90 KiB limit; the 64 KiB probe and the table fit.
  (
    ulimit -f 90
    "$sim" train --config basic --episodes 15 --eval-every 0 --quiet --seed 1 --qtable "$dir/F" \
      --trajectory-csv "$dir/c.csv" >"$work/out" 2>"$work/err"
  ) && fail "7: a CSV past the file size limit exited 0"
  grep -qF "$dir/c.csv" "$work/err" && grep -qF "File too large" "$work/err" ||
    fail "7: the error does not name the CSV and the reason: $(head -c 300 "$work/err")"
  [[ -z "$(find "$dir" -name '.*.tmp.*')" ]] || fail "7: temporaries left: $(find "$dir" -name '.*.tmp.*')"
  "$sim" inspect "$dir/F" >/dev/null || fail "7: the table saved before the CSV does not load"
  # A tiny limit: the probe of the table's folder fails, naming the flag, and leaves nothing.
  (
    ulimit -f 1
    "$sim" train --config basic --episodes 1 --qtable "$dir/G" >"$work/out" 2>"$work/err"
  ) && fail "7: a 1 KiB file size limit exited 0"
  grep -qF -- "--qtable" "$work/err" && grep -qF "File too large" "$work/err" ||
    fail "7: the probe's error does not name --qtable and the reason: $(head -c 300 "$work/err")"
  [[ -z "$(find "$dir" -name '.G.tmp.*')" ]] || fail "7: the probe left a temporary"
  echo "ok   7: past the file size limit: $(head -c 200 "$work/err" | tr '\n' ' ')"
}

# padded_table FILE STATES: a valid table of STATES x 1 action, padded with blank lines up to
# the size its header allows (the largest file of that header).
padded_table() {
  python3 - "$1" "$2" <<'PY'
import sys, zlib
path, states = sys.argv[1], int(sys.argv[2])
head = ["qrecover-qtable 1", "library_version: 0.1.0", "config: custom", "training_episodes: 0",
        "states: %d" % states, "actions: 1", "bin_edges_rad: ", "action 0: 0.2 0"]
rows = ["q %d: 0" % s for s in range(states)] + ["visits %d: 0" % s for s in range(states)]
body = "\n".join(head + rows) + "\n"
limit = (2 << 20) + 80 + 60 * states + 46 * states  # io::table_file_size_limit(states, 1)
body += "\n" * (limit - len(body) - len("crc32: 00000000\n"))
open(path, "w").write(body + "crc32: %08x\n" % zlib.crc32(body.encode()))
PY
}

# ---- 8. a valid table with a huge header: memory a small multiple of the file's size ----
case_8() {
  if sanitized; then
    echo "skip 8: a sanitizer build (its shadow memory defeats ulimit -v)"
    return
  fi
  local dir="$work/c8" limit
  mkdir -p "$dir"
  padded_table "$dir/big" 200000
  # Ten times the file (23 MB) as address space: the reader that kept a pointer a line needed
  # more than 550 MB; an allocation past the limit fails at once, whatever the machine's load.
  limit=$(($(stat -c %s "$dir/big") * 10 / 1024))
  (
    ulimit -v "$limit"
    "$sim" inspect "$dir/big" >"$work/out" 2>"$work/err"
  ) || fail "8: inspect of a padded 200000-state table failed under ulimit -v $limit: $(head -c 300 "$work/err")"
  grep -qF "states: 200000" "$work/out" || fail "8: inspect did not show the table"
  echo "ok   8: a padded 200000 x 1 table inspected within ulimit -v $limit KiB"
}

# ---- 9. --force-new on a large file: kept without reading it; out of memory names the file ----
case_9() {
  if sanitized; then
    echo "skip 9: a sanitizer build (its shadow memory defeats ulimit -v)"
    return
  fi
  local dir="$work/c9" blocks
  mkdir -p "$dir"
  truncate -s 2G "$dir/F"  # sparse: takes no disk, 2 GiB to read
  (
    ulimit -v 400000  # far less than the file: reading it would fail
    train_quick --qtable "$dir/F" --force-new >"$work/out" 2>"$work/err"
  ) || fail "9: --force-new on a 2 GiB file failed under ulimit -v 400000: $(head -c 300 "$work/err")"
  [[ "$(stat -c %s "$dir/F.bak")" == 2147483648 ]] || fail "9: F.bak is not the old 2 GiB file"
  blocks="$(stat -c %b "$dir/F.bak" 2>/dev/null || echo none)"
  [[ "$blocks" =~ ^[0-9]+$ ]] && ((blocks < 1024)) || fail "9: F.bak was copied ($blocks blocks), not kept"
  "$sim" inspect "$dir/F" >/dev/null || fail "9: F is not the new table"
  # A table too big for the memory left: the error says which file, and the file stays.
  padded_table "$dir/G" 200000
  local before
  before="$(sum "$dir/G")"
  (
    ulimit -v 60000
    "$sim" train --config basic --episodes 1 --qtable "$dir/G" >"$work/out" 2>"$work/err"
  ) && fail "9: loading a 23 MB table under ulimit -v 60000 exited 0"
  grep -qF "$dir/G" "$work/err" && grep -qF "out of memory" "$work/err" ||
    fail "9: the out-of-memory error does not name the file: $(head -c 300 "$work/err")"
  [[ "$before" == "$(sum "$dir/G")" ]] || fail "9: G was modified"
  echo "ok   9: a 2 GiB table kept as F.bak without reading it; $(head -c 200 "$work/err")"
}

# ---- 10. BOOLEAN flags that took any number ----
case_10() {
  local flag value
  for flag in --predict-state --delay-reward --exploit-tried-only --restore-best; do
    for value in 0x1 -5 0.0001 "" 2 1.5 1,2 1e0 99999999999999999999; do
      run_refused "10 $flag '$value'" "is not true or false" \
        train --config best --episodes 1 "$flag" "$value" >/dev/null || true
      grep -qF -- "$flag" "$work/err" || fail "10: the error does not name $flag"
    done
  done
  local dir="$work/c10"
  mkdir -p "$dir"
  for value in on yes TRUE 1 off No false 0; do
    rm -f "$dir/P" "$dir/P.lock"
    "$sim" train --config best --episodes 1 --eval-every 0 --quiet --seed 1 \
      --predict-state "$value" --qtable "$dir/P" >/dev/null ||
      fail "10: --predict-state '$value' refused"
    local want=off
    [[ "$value" =~ ^(on|yes|TRUE|1)$ ]] && want=on
    "$sim" inspect "$dir/P" | grep -qE "predict_state = $want\$" ||
      fail "10: --predict-state '$value' did not mean $want"
  done
  echo "ok   10: BOOLEAN flags take true/false, on/off, yes/no, 1/0 only"
}

# ---- 11. standard output that cannot be written ----
case_11() {
  local dir="$work/c11" status
  mkdir -p "$dir"
  local what
  for what in "train --config basic --episodes 1 --eval-every 0 --qtable $dir/F" "inspect $good" \
    "experiment --seeds 1 --max-episodes 2 --no-pi" "experiment --seeds 1 --max-episodes 2 --no-pi --json"; do
    status=0
    # shellcheck disable=SC2086  # the words of $what are the arguments
    "$sim" $what >/dev/full 2>"$work/err" || status=$?
    [[ $status != 0 ]] || fail "11: '$what' >/dev/full exited 0"
    grep -qF "cannot write standard output" "$work/err" ||
      fail "11: '$what' >/dev/full says nothing: $(head -c 300 "$work/err")"
  done
  echo "ok   11: >/dev/full: $(head -c 200 "$work/err")"
}

# ---- 12. standard output (or input, or error) closed ----
case_12() {
  local dir="$work/c12"
  mkdir -p "$dir"
  "$sim" train --config basic --episodes 2 --eval-every 1 --seed 1 --qtable "$dir/F" \
    --trajectory-csv "$dir/c.csv" >&- 2>"$work/err" || true
  grep -qxE '[0-9]+' "$dir/F.lock" || fail "12: F.lock holds more than a pid: $(head -c 200 "$dir/F.lock")"
  "$sim" inspect "$dir/F" >/dev/null || fail "12: F does not load"
  head -1 "$dir/c.csv" | grep -q '^episode,' || fail "12: the CSV does not start with its header"
  grep -qF "cannot write standard output" "$work/err" || fail "12: the closed stdout not reported"
  "$sim" train --config basic --episodes 1 --eval-every 0 --seed 1 --qtable "$dir/F" 2>&- >/dev/null ||
    fail "12: train with stderr closed failed"
  grep -qxE '[0-9]+' "$dir/F.lock" || fail "12: F.lock holds more than a pid (stderr closed)"
  "$sim" inspect "$dir/F" >/dev/null || fail "12: F does not load (stderr closed)"
  echo "ok   12: with stdout or stderr closed the lock holds its pid, the table and CSV are theirs"
}

# ---- 13. a stored value beyond its flag's bounds (resealed) ----
# edit_and_reseal FILE PYTHON_REGEX REPLACEMENT
edit_and_reseal() {
  python3 - "$@" <<'PY'
import re, sys, zlib
path, pattern, replacement = sys.argv[1:4]
text = open(path, "rb").read()
body = text[: text.rindex(b"crc32: ")]
body, n = re.subn(pattern.encode(), replacement.encode(), body, flags=re.M)
assert n == 1, "pattern not found"
open(path, "wb").write(body + b"crc32: %08x\n" % zlib.crc32(body))
PY
}

case_13() {
  local dir="$work/c13"
  mkdir -p "$dir"
  "$sim" train --config best --episodes 3 --eval-every 0 --quiet --seed 1 --trim-gain 5 \
    --qtable "$dir/F" >/dev/null || fail "13: train failed"
  "$sim" inspect "$dir/F" | grep -q "^learned trim: " || fail "13: inspect does not show the trim"
  cp "$dir/F" "$dir/huge"
  edit_and_reseal "$dir/huge" '^trim_rad_s: .*$' 'trim_rad_s: 1e+308'
  cp "$dir/F" "$dir/limit"
  edit_and_reseal "$dir/limit" '^hyperparameter trim_limit_deg_s: .*$' 'hyperparameter trim_limit_deg_s: 5000'
  local f before
  for f in huge limit; do
    before="$(sum "$dir/$f")"
    run_refused "13 inspect ($f)" "$dir/$f:" inspect "$dir/$f" || true
    grep -qE "beyond the trim limit|outside \[0, 1000\]" "$work/err" ||
      fail "13: the error does not say which bound: $(cat "$work/err")"
    run_refused "13 train --qtable ($f)" "$dir/$f:" train --config best --episodes 1 \
      --trim-gain 5 --qtable "$dir/$f" || true
    [[ "$before" == "$(sum "$dir/$f")" ]] || fail "13: the refused file $f was modified"
  done
}

# ---- 14. a device node at F.lock or given to inspect; messages that name the file as given ----
case_14() {
  local dir="$work/c14"
  mkdir -p "$dir"
  mkfifo "$dir/F.lock"
  run_refused "14 a FIFO at F.lock" "is a FIFO (named pipe), not a regular file; refusing to open it" \
    train --config basic --episodes 1 --qtable "$dir/F" || true
  [[ -p "$dir/F.lock" ]] || fail "14: the FIFO at F.lock was replaced"
  if strace -f -o /dev/null true 2>/dev/null; then
    # Not even opened: the trace of inspect holds no open of the device.
    "$sim" inspect /dev/zero >/dev/null 2>&1 && fail "14: inspect /dev/zero exited 0"
    strace -f -e trace=open,openat,openat2,creat -o "$dir/trace" "$sim" inspect /dev/zero >/dev/null 2>&1 || true
    grep -q 'open' "$dir/trace" || fail "14: the trace holds no open at all: it shows nothing"
    ! grep -q '"/dev/zero"' "$dir/trace" || fail "14: inspect opened /dev/zero: $(grep /dev/zero "$dir/trace")"
    rm "$dir/F.lock"
    mknod "$dir/F.lock" c 1 3 2>/dev/null || mkfifo "$dir/F.lock"
    strace -f -e trace=open,openat,openat2,creat -o "$dir/trace" "$sim" train --config basic --episodes 1 \
      --qtable "$dir/F" >/dev/null 2>&1 || true
    grep -q '"/' "$dir/trace" || fail "14: the trace of train holds no path: it shows nothing"
    ! grep -q "F.lock\"" "$dir/trace" || fail "14: train opened the node at F.lock: $(grep F.lock "$dir/trace")"
  else
    echo "note: strace cannot trace here; the never-opened checks of 14 are skipped"
  fi
  printf 'x\n' >"$dir/plain"
  run_refused "14 --trajectory-csv FILE/" "not a folder" train --trajectory-csv "$dir/plain/" || true
  run_refused "14 inspect /proc/self/status" "not a file on disk" inspect /proc/self/status || true
  if grep -qF "more than 0 bytes" "$work/err"; then
    fail "14: /proc/self/status said 'more than 0 bytes'"
  fi
  echo "ok   14: nodes refused before they are opened; FILE/ and /proc files named for what they are"
}

# ---- 15. newlines and control bytes in file names ----
case_15() {
  local dir="$work/c15"
  mkdir -p "$dir"
  local name="$dir/a"$'\n'"saved F"
  "$sim" train --config basic --episodes 1 --eval-every 0 --seed 1 --qtable "$name" \
    --trajectory-csv "$dir/c"$'\t'".csv" >"$work/out" 2>"$work/err" || fail "15: train failed"
  if grep -qx "saved F" "$work/out"; then
    fail "15: a file name forged a line: $(cat "$work/out")"
  fi
  grep -qF "saved \$'$dir/a\\nsaved F'" "$work/out" || fail "15: the name is not quoted: $(tail -2 "$work/out")"
  grep -qF "wrote \$'$dir/c\\t.csv'" "$work/out" || fail "15: the CSV name is not quoted"
  "$sim" inspect "$name" >"$work/out" || fail "15: inspect failed"
  [[ "$(head -c 2 "$work/out")" == "\$'" ]] || fail "15: inspect does not quote the name"
  printf 'x\n' >"$dir/bad"$'\n'"name"
  "$sim" inspect "$dir/bad"$'\n'"name" >/dev/null 2>"$work/err" && fail "15: a bad table loaded"
  [[ "$(wc -l <"$work/err")" == 1 ]] || fail "15: the error spans lines: $(cat "$work/err")"
  echo "ok   15: names quoted: $(grep -F saved "$work/out" | head -1) $(head -c 120 "$work/err")"
}

# ---- 16. an output that is a table being trained, or any table ----
case_16() {
  local dir="$work/c16"
  mkdir -p "$dir"
  start_trainer "$dir"
  run_refused "16 --json-file a table being trained" "is the table file of a trainer that runs" \
    experiment --seeds 1 --max-episodes 2 --no-pi --json-file "$dir/F" || true
  grep -qF -- "--json-file" "$work/err" || fail "16: the error does not name --json-file"
  kill -KILL "$background"
  wait "$background" 2>/dev/null || true
  background=""
  "$sim" inspect "$dir/F" >/dev/null || fail "16: the trained table was replaced"
  # Locked, not saved yet: still a table that runs.
  exec 9>"$dir/H.lock"
  flock -n 9 || fail "16: could not lock H.lock"
  run_refused "16 --trajectory-csv a locked table not saved yet" "trainer that runs" \
    train --config basic --episodes 1 --trajectory-csv "$dir/H" || true
  exec 9>&-
  [[ ! -e "$dir/H" ]] || fail "16: H was created"
  cp "$good" "$dir/T"
  local before
  before="$(sum "$dir/T")"
  run_refused "16 --trajectory-csv an existing table" "is a qrecover table file" \
    train --config basic --episodes 1 --trajectory-csv "$dir/T" || true
  run_refused "16 --json-file an existing table" "is a qrecover table file" \
    experiment --seeds 1 --max-episodes 2 --no-pi --json-file "$dir/T" || true
  [[ "$before" == "$(sum "$dir/T")" ]] || fail "16: the table T was replaced"
}

if (($# == 0)); then
  set -- 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16
fi
run_cases "$@"
