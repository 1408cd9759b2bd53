# Shared by the CLI attack scripts (cli_hostile.sh, cli_hostile2.sh): sourced after `set -euo
# pipefail` with QRECOVER_SIM as $1; gives a scratch folder, the check helpers and a valid table.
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

# Whether $sim was built with a sanitizer: its shadow memory defeats ulimit -v and peak-memory
# measurements, so those checks are skipped there.
sanitized() { grep -qa -e __asan_init -e __tsan_init -e __msan_init "$sim"; }

# A valid table to attack, made once.
good="$work/good.qtable"
train_quick --qtable "$good" >/dev/null


# run_cases CASE...: runs case_CASE for each, then fails the script if any check failed.
run_cases() {
  local c
  for c in "$@"; do
    "case_$c"
  done
  if ((failures > 0)); then
    echo "$failures check(s) failed" >&2
    exit 1
  fi
}
