# Guest test "rig" (busybox sh, run as /test by /init): `hydrac emulate` (the
# simulated rig) in the background, then `hydrac rig` (the driver) on the
# shipped rig4 spec for a few seconds of set1, both over vcan0, both
# SCHED_FIFO + mlockall, with candump observing. The host checks the driver's
# own bus log (/out/rig/rig_bus.log) against candump's and the driver's
# report. Parameters (files written by can-test): /rig-duration (s),
# /rig-warmup (s), /rig-controller, /rig-extra (`--dry-run` or empty).
. /guest-lib.sh
duration=$(cat /rig-duration)
spec=$(cat /rig-spec)
controller=$(cat /rig-controller)
extra=$(cat /rig-extra)
start_candump
hydrac emulate "$spec" --iface vcan0 --experiment set1 --realtime --out /out/emulator \
  > /out/emulate.txt 2>&1 &
emu_pid=$!
# TCG translates code on first use: let the emulator's loop warm up.
sleep "$(cat /rig-warmup)"
# $extra is one flag or nothing: unquoted on purpose.
# shellcheck disable=SC2086
hydrac rig "$spec" --iface vcan0 --experiment set1 --controller "$controller" --realtime \
  --duration "$duration" $extra --out /out/rig > /out/rig.txt 2>&1
rig_rc=$?
# The emulator runs until SIGTERM (exit 0 then; 3 if its plant diverged).
kill -TERM "$emu_pid"
wait "$emu_pid"
emu_rc=$?
stop_candump
echo "--- hydrac rig (exit status $rig_rc) ---"
cat /out/rig.txt
echo "--- hydrac emulate (exit status $emu_rc) ---"
cat /out/emulate.txt
[ "$rig_rc" = 0 ] && [ "$emu_rc" = 0 ]
