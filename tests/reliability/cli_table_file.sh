#!/usr/bin/env bash
# CLI-level reliability of `qrecover-sim train --qtable F`:
#  1. a damaged F (truncated, bit-flipped, padded with garbage, emptied, replaced by noise,
#     holding a nan, from another config) makes train exit non-zero, name F, and leave F
#     byte-identical;
#  2. SIGKILL during repeated saves never leaves F unloadable (`inspect F` exits 0), and the
#     training episode count in F never goes back.
# Usage: cli_table_file.sh QRECOVER_SIM [KILL_ROUNDS]
set -euo pipefail

sim="$1"
kill_rounds="${2:-40}"
work="$(mktemp -d "${TMPDIR:-/tmp}/qrecover-cli-rel-XXXXXX")"
trap 'rm -rf "$work"' EXIT
failures=0

fail() {
  echo "FAIL: $*" >&2
  failures=$((failures + 1))
}

# Deterministic damage, done by python3 (bytes in, bytes out).
damage() {  # damage KIND FILE
  python3 - "$1" "$2" <<'PY'
import random, sys, zlib
kind, path = sys.argv[1], sys.argv[2]
data = open(path, "rb").read()
rng = random.Random(4)
if kind == "truncated":
    data = data[: len(data) // 2]
elif kind == "bitflip":
    i = len(data) // 2
    data = data[:i] + bytes([data[i] ^ 0x04]) + data[i + 1:]
elif kind == "padded":
    data = data + b"\x00\x17garbage after the end\n"
elif kind == "emptied":
    data = b""
elif kind == "noise":
    data = bytes(rng.randrange(256) for _ in range(4096))
elif kind == "nan":
    # A nan in the first Q row, with a correct checksum: refused for the nan itself.
    text = data.decode()
    at = text.index("\nq 0: ") + len("\nq 0: ")
    end = text.index(" ", at)
    text = text[:at] + "nan" + text[end:]
    body = text[: text.rindex("crc32: ")]
    data = (body + "crc32: %08x\n" % zlib.crc32(body.encode())).encode()
else:
    sys.exit("unknown damage " + kind)
open(path, "wb").write(data)
PY
}

episodes_in() {  # the "training episodes" count that inspect prints
  "$sim" inspect "$1" | sed -n 's/.*training episodes: *\([0-9]*\).*/\1/p' | head -n 1
}

table="$work/robot.qtable"
"$sim" train --qtable "$table" --config basic --episodes 3 --quiet --seed 1 >/dev/null
"$sim" inspect "$table" >/dev/null || fail "inspect refuses a freshly saved table"
good="$work/good.qtable"
cp "$table" "$good"

for kind in truncated bitflip padded emptied noise nan; do
  cp "$good" "$table"
  damage "$kind" "$table"
  before="$(sha256sum <"$table")"
  set +e
  "$sim" train --qtable "$table" --config basic --episodes 2 --quiet --seed 1 >"$work/out" \
    2>"$work/err"
  status=$?
  set -e
  after="$(sha256sum <"$table")"
  if [[ $status -eq 0 ]]; then
    fail "$kind: train exited 0"
  fi
  if ! grep -qF "$table" "$work/err"; then
    fail "$kind: the error does not name $table: $(cat "$work/err")"
  fi
  if [[ "$before" != "$after" ]]; then
    fail "$kind: train modified $table"
  fi
  if "$sim" inspect "$table" >/dev/null 2>&1; then
    fail "$kind: inspect accepted the damaged file"
  fi
  echo "ok   $kind: exit $status, file unchanged: $(head -c 200 "$work/err")"
done

# A table learnt under another configuration is refused too.
cp "$good" "$table"
before="$(sha256sum <"$table")"
if "$sim" train --qtable "$table" --config optimized --episodes 1 --quiet >/dev/null 2>"$work/err"; then
  fail "other config: train exited 0"
fi
grep -qF "$table" "$work/err" || fail "other config: the error does not name $table"
[[ "$before" == "$(sha256sum <"$table")" ]] || fail "other config: train modified $table"
echo "ok   other config: $(head -c 200 "$work/err")"

# --force-new (when the CLI has it): starts fresh and keeps the damaged file as F.bak.
# (The help is read whole first: grep -q would stop reading early, and with pipefail the
# program's SIGPIPE would count as "no such flag".)
train_help="$("$sim" train --help 2>&1)"
if grep -q -- "--force-new" <<<"$train_help"; then
  cp "$good" "$table"
  damage bitflip "$table"
  damaged_sum="$(sha256sum <"$table")"
  rm -f "$table".bak*
  "$sim" train --qtable "$table" --config basic --force-new --episodes 1 --quiet >/dev/null ||
    fail "--force-new: train failed"
  [[ -f "$table.bak" && "$(sha256sum <"$table.bak")" == "$damaged_sum" ]] ||
    fail "--force-new: $table.bak is missing or differs from the old file"
  "$sim" inspect "$table" >/dev/null || fail "--force-new: the new table does not load"
  echo "ok   --force-new: old file kept as $table.bak"
else
  echo "note: qrecover-sim train has no --force-new; that check is skipped"
fi

# SIGKILL at random moments while train saves after every episode.
cp "$good" "$table"
previous="$(episodes_in "$table")"
RANDOM=7
for ((round = 1; round <= kill_rounds; round++)); do
  "$sim" train --qtable "$table" --config basic --episodes 1000000 --quiet --seed "$round" >/dev/null 2>&1 &
  pid=$!
  sleep "0.$(printf '%03d' $((20 + RANDOM % 400)))"
  kill -KILL "$pid" 2>/dev/null || true
  wait "$pid" 2>/dev/null || true
  if ! "$sim" inspect "$table" >/dev/null 2>"$work/err"; then
    fail "kill round $round: inspect refuses the table: $(cat "$work/err")"
    break
  fi
  now="$(episodes_in "$table")"
  if ((now < previous)); then
    fail "kill round $round: training episodes went back from $previous to $now"
  fi
  previous="$now"
done
leftovers="$(find "$work" -name '.robot.qtable.tmp.*' | wc -l)"
echo "ok   $kill_rounds SIGKILLs during training: the table always loaded; $previous training" \
  "episodes in it at the end; $leftovers temporary files left by kills inside a save"

if ((failures > 0)); then
  echo "$failures check(s) failed" >&2
  exit 1
fi
