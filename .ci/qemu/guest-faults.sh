# Guest test "faults" (busybox sh, run as /test by /init): the fault
# campaign on the kernel's CAN stack. `hydrac emulate` runs in the
# background, started afresh at set1's start before the emulator-kill case,
# the interface case, the DBC-mapped case and the joint-limit case; per case
# a fresh `hydrac rig` (rig4, set1, c1, closed loop) is
# started with its own candump observer, the fault is injected after
# /faults-at seconds, and the driver must end in the safe state (exit 4).
# The host checks each case's report, CSV and bus log against candump's.
# Cases (in this order; the last two take the emulator and the interface):
#   stop_frame      cansend of the operator stop frame 0x050#01
#   garbage_flood   cangen: random 8-byte frames on the boom sensor id 0x182
#   emulator_killed SIGKILL to the emulator (sensors go stale)
#   interface_down  ip link set vcan0 down
#   sensor_nan      on the DBC-mapped rig4 (float32 swing position): swing
#                   sensor frames whose position is NaN (cangen, 20 ms)
#   joint_limit     the reference drives the swing into the rig's joint margin
#                   (experiment past_limit of /spec/rig4_past_limit.yaml)
. /guest-lib.sh
at=$(cat /faults-at)

spec=/spec/rig4.yaml
start_emulator() {
  hydrac emulate "$spec" --iface vcan0 --experiment set1 --realtime --out "/out/emulator-$1" \
    > "/out/emulate-$1.txt" 2>&1 &
  emu_pid=$!
  sleep "$(cat /rig-warmup)"
}

# run_case NAME COMMAND...: candump + driver, COMMAND after $at s.
run_case() {
  name=$1
  shift
  start_candump
  hydrac rig "${case_spec:-$spec}" --iface vcan0 --experiment "${experiment:-set1}" --controller c1 --realtime \
    --duration 6 --out "/out/$name" > "/out/$name.txt" 2>&1 &
  rig_pid=$!
  sleep "$at"
  "$@"
  wait "$rig_pid"
  echo "$name: hydrac rig exit status $?" | tee "/out/$name.status"
  stop_candump
  mv /out/candump.log "/out/$name.candump.log"
}

start_emulator 1
run_case stop_frame cansend vcan0 050#01
run_case garbage_flood cangen vcan0 -I 182 -L 8 -D r -g 1 -n 100
kill -TERM "$emu_pid"
wait "$emu_pid"
# A fresh plant at set1's start: the flood's case may end late (a
# pressure or joint limit seconds after the flood, on a starved host),
# with the swing away from the start pose the next driver checks.
start_emulator 2
run_case emulator_killed kill -KILL "$emu_pid"
wait "$emu_pid" 2> /dev/null
start_emulator 3
run_case interface_down ip link set vcan0 down
ip link set vcan0 up
kill -TERM "$emu_pid"
wait "$emu_pid"
spec=/spec/rig4_dbc.yaml
start_emulator 4
# A lone NaN frame is superseded by the next real sample within the period
# (the driver uses the newest): a burst makes a NaN the newest.
run_case sensor_nan cangen vcan0 -I 181 -L 8 -D FFFFFFFF00000000 -g 0.2 -n 100
kill -TERM "$emu_pid"
wait "$emu_pid"
# Last: it leaves the swing at its margin. A fresh plant at set1's start.
spec=/spec/rig4.yaml
start_emulator 5
case_spec=/spec/rig4_past_limit.yaml experiment=past_limit run_case joint_limit true
kill -TERM "$emu_pid"
wait "$emu_pid"
cat /out/*.status
# Every driver ended in the safe state (exit 4); the host checks the rest.
[ "$(grep -c 'exit status 4$' /out/*.status | awk -F: '{ s += $2 } END { print s }')" = 6 ]
