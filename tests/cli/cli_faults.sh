# Outputs that cannot be written whole (sourced by run_cli_tests.sh): issue 20, item 5. Each case must leave
# no partial output (nor a temporary file once a later write succeeds), the previous output intact and the
# input untouched, and exit 1 naming the output.
FIN="$M/semiregular/wtt_reg_bunny_6_18_66_258_1026_4098_16386.off"   # 1.5 MB of OFF
cp "$FIN" "$T/fin.off"
"$HWM" normalize "$T/fin.off" "$T/fref.off" > /dev/null
mkdir -p "$T/fo"
"$HWM" normalize "$M/semiregular/fixtures/wtt_ico_12_42_162_642.off" "$T/fo/old.off" > /dev/null
cp "$T/fo/old.off" "$T/fold_copy.off"
leftovers() { find "$1" -name '.*.tmp.*' | wc -l; }

# ulimit -f: the write stops at 64 KiB (SIGXFSZ is ignored, the write fails with EFBIG).
( ulimit -f 64; "$HWM" normalize "$T/fin.off" "$T/fo/old.off" > /dev/null 2> "$T/ferr.txt" ); rc=$?
check "ulimit -f: exit 1 naming the output" test $rc -eq 1 -a -n "$(grep -F "$T/fo/old.off" "$T/ferr.txt")"
check "ulimit -f: the previous output is intact" cmp -s "$T/fo/old.off" "$T/fold_copy.off"
check "ulimit -f: no temporary file left" test "$(leftovers "$T/fo")" -eq 0
check "ulimit -f: the input is untouched" cmp -s "$T/fin.off" "$FIN"

# A process killed at any point of its write: the output is absent or whole.
mkdir -p "$T/fk"
killed_ok=1
for delay in 0.02 0.05 0.08 0.11 0.14 0.2 0.3; do
  rm -f "$T/fk/out.off"
  "$HWM" normalize "$T/fin.off" "$T/fk/out.off" > /dev/null 2>&1 &
  pid=$!
  sleep "$delay"
  kill -9 "$pid" 2> /dev/null
  wait "$pid" 2> /dev/null
  if [[ -e $T/fk/out.off ]] && ! cmp -s "$T/fk/out.off" "$T/fref.off"; then killed_ok=0; fi
done
check "kill -9 during the write: the output is absent or whole" test $killed_ok -eq 1
# What a writer killed inside its write leaves: a partial temporary file under its (now dead) PID. The next
# write of that output removes it, and keeps the temporary file of a writer that still runs.
sleep 0.01 & dead=$!; wait $dead
head -c 1000 "$T/fref.off" > "$T/fk/.out.off.tmp.$dead.77"
head -c 1000 "$T/fref.off" > "$T/fk/.out.off.tmp.$$.78"
"$HWM" normalize "$T/fin.off" "$T/fk/out.off" > /dev/null
check "a later write removes the temporary file of a killed writer" test ! -e "$T/fk/.out.off.tmp.$dead.77"
check "a later write keeps the temporary file of a running writer" test -e "$T/fk/.out.off.tmp.$$.78"
rm -f "$T/fk/.out.off.tmp.$$.78"
check "the output after a killed writer is whole" cmp -s "$T/fk/out.off" "$T/fref.off"
check "kill -9: the input is untouched" cmp -s "$T/fin.off" "$FIN"

# Disk full and a read-only folder: small tmpfs mounts where this machine allows them (root), else a
# folder without write permission (any other user).
mkdir -p "$T/full" "$T/ro"
if mount -t tmpfs -o size=256k tmpfs "$T/full" 2> /dev/null; then
  "$HWM" normalize "$T/fin.off" "$T/full/out.off" > /dev/null 2> "$T/ferr.txt"; rc=$?
  check "disk full: exit 1, 'write failed' naming the output" test $rc -eq 1 -a -n "$(grep -F "$T/full/out.off: write failed" "$T/ferr.txt")"
  check "disk full: nothing left on the full disk" test -z "$(ls -A "$T/full")"
  umount "$T/full"
else
  echo "skip disk full: this machine does not allow mounting a small tmpfs"
fi
if mount -t tmpfs -o ro,size=64k tmpfs "$T/ro" 2> /dev/null || { [[ $(id -u) -ne 0 ]] && chmod 555 "$T/ro"; }; then
  "$HWM" normalize "$T/fin.off" "$T/ro/out.off" > /dev/null 2> "$T/ferr.txt"; rc=$?
  check "read-only folder: exit 1 naming the output" test $rc -eq 1 -a -n "$(grep -F "$T/ro/out.off: cannot write" "$T/ferr.txt")"
  check "read-only folder: nothing written" test -z "$(ls -A "$T/ro")"
  mountpoint -q "$T/ro" && umount "$T/ro"
  chmod 755 "$T/ro"
else
  echo "skip read-only folder: neither a read-only mount nor a permission can stop this user"
fi
check "faults: the input is untouched" cmp -s "$T/fin.off" "$FIN"
