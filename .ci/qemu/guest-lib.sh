# Shared by the guest tests (busybox sh, sourced by /test): candump as the
# independent observer of vcan0.

# Starts `candump -L` on vcan0 writing /out/candump.log and waits until its
# socket is registered (one more CAN_RAW receiver on vcan0 in
# /proc/net/can/rcvlist_all), so it sees the first frame of the test.
start_candump() {
  before=$(receivers)
  candump -L -d vcan0 > /out/candump.log 2> /out/candump.err &
  candump_pid=$!
  i=0
  while [ "$(receivers)" -le "$before" ] && [ "$i" -lt 100 ]; do sleep 0.05; i=$((i + 1)); done
  echo "candump (pid $candump_pid) listening after $i polls"
}

# Lets candump drain its socket, then stops it (SIGTERM: it leaves its loop
# and exits normally, flushing stdout).
stop_candump() {
  sleep 0.5
  kill -TERM "$candump_pid"
  wait "$candump_pid"
  echo "candump exit status $? ($(wc -l < /out/candump.log) lines)"
}

# Number of CAN_RAW receivers of all ids registered on vcan0 (an empty list
# shows as "(vcan0: no entry)").
receivers() {
  n=$(grep vcan0 /proc/net/can/rcvlist_all 2> /dev/null | grep -vc 'no entry')
  echo "${n:-0}"
}
