#!/usr/bin/env bash
# Exit codes of `fogscreen scan` and `fogscreen touch` when nothing came up (issue #20): no scanner
# ever found is 3, TUIO that cannot be opened is 1, a bad --tuio is 1 with the reason, and an IPv6
# literal in brackets is taken. Usage: exit_codes_test.sh FOGSCREEN WORKDIR
set -uo pipefail
app="$1"; work="$2"
rm -rf "$work"; mkdir -p "$work"; cd "$work"
fail() { echo "FAIL: $*"; exit 1; }
cat > installation.json <<JSON
{"version": 1, "screen": {"width_m": 2.0, "height_m": 1.5},
 "outputs": [{"name": "front", "view": "front", "size_px": [64, 48]}], "scene": "scene.json",
 "touch": {"scanner": {"port": "$work/no-such-tty"}, "placement": {"position_m": [0, -0.85], "rotation_deg": 90}}}
JSON
echo '{"models": []}' > scene.json

"$app" scan --port "$work/no-such-tty" --seconds 1 > scan.out 2> scan.err; rc=$?
[ "$rc" -eq 3 ] || fail "scan without a scanner: exit $rc, expected 3"
grep -q "no scan was ever received" scan.err || fail "scan: no reason given: $(cat scan.err)"

"$app" touch --installation installation.json --duration 1 > touch.out 2>&1; rc=$?
[ "$rc" -eq 3 ] || fail "touch without a scanner: exit $rc, expected 3"
grep -q "no scan was ever received from the scanner" touch.out || fail "touch: no reason given"

# TCP TUIO on an address this host does not have: the bind fails at once, no DNS involved.
"$app" touch --installation installation.json --tcp --tuio 192.0.2.1:3333 --duration 1 > tuio.out 2>&1; rc=$?
[ "$rc" -eq 1 ] || fail "touch with TUIO that cannot open: exit $rc, expected 1"
grep -q "TUIO could not be opened" tuio.out || fail "touch: TUIO failure not reported: $(cat tuio.out)"

"$app" touch --installation installation.json --tuio "[::1]:0" --duration 1 > port.out 2>&1; rc=$?
[ "$rc" -eq 2 ] || fail "touch --tuio [::1]:0: exit $rc, expected 2 (a usage error)"
grep -q "the port must be 1..65535" port.out || fail "touch: bad port not explained: $(cat port.out)"

"$app" touch --installation installation.json --tuio "[::1]:3333" --duration 1 > v6.out 2>&1; rc=$?
if grep -q "tuio udp ::1:3333" v6.out; then
  echo "note: no IPv6 loopback here; [::1] was parsed but could not be opened"
else
  [ "$rc" -eq 3 ] || fail "touch --tuio [::1]:3333: exit $rc, expected 3 (parsed, TUIO open, no scanner)"
  grep -q -- "outputs: TUIO udp ::1:3333" v6.out || fail "touch --tuio [::1]:3333: TUIO not opened: $(cat v6.out)"
fi
echo "PASS: scan 3, touch 3, TUIO failure 1, bad port 2, [::1] accepted"
