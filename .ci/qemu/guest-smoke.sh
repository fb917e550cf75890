# Guest test "smoke" (busybox sh, run as /test by /init): vcan-smoke's peer and
# driver over vcan0, candump observing. The host checks the logs in /out.
. /guest-lib.sh
start_candump
vcan-smoke peer --iface vcan0 > /out/peer.txt 2>&1 &
peer_pid=$!
vcan-smoke drive --iface vcan0 --log /out/driver.log --periods 300 --period-ms 10
drive_rc=$?
wait "$peer_pid"
peer_rc=$?
cat /out/peer.txt
stop_candump
echo "drive exit status $drive_rc, peer exit status $peer_rc"
[ "$drive_rc" = 0 ] && [ "$peer_rc" = 0 ]
