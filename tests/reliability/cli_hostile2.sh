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

if (($# == 0)); then
  set -- 1
fi
run_cases "$@"
