#!/bin/sh
# The second serial port (ttyS1) reaches a host peer: five request/response round trips with
# host/serial_echo.py, which answers "ping N" with "pong 7N" and checks it saw pings 1..5.
#@ timeout: 30
#@ serial1-peer: host/serial_echo.py
. /scenarios/lib.sh

[ -c "$DH_SERIAL1" ] || fail "$DH_SERIAL1 is not a character device"
stty -F "$DH_SERIAL1" raw -echo 115200 || fail "stty on $DH_SERIAL1"
exec 3<>"$DH_SERIAL1"
for n in 1 2 3 4 5; do
  echo "ping $n" >&3
  read -t 5 -r reply <&3 || fail "no reply from the host peer to ping $n"
  reply=$(echo "$reply" | tr -d '\r')
  [ "$reply" = "pong $((n * 7))" ] || fail "ping $n: expected 'pong $((n * 7))', got '$reply'"
  note "ping $n -> $reply"
done
exit 0
