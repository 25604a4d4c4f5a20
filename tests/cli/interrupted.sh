#!/bin/sh
# interrupted.sh SIGNAL PATTERN COMMAND...: runs COMMAND in the background, waits (up to 20 s)
# until a file whose name matches the grep PATTERN exists here (a hidden temporary), sends it
# SIGNAL, and prints the exit status it died with and the files left that start with "ok", ".ok"
# or "probe-" (or "nothing left"). With STDIN_FILE set, COMMAND reads that file from a pipe that
# stays open, as from a producer that has not finished.
set -u
sig=$1 pattern=$2
shift 2
if [ -n "${STDIN_FILE:-}" ]; then
  rm -f in.fifo
  mkfifo in.fifo
  "$@" < in.fifo &
  pid=$!
  exec 3> in.fifo
  cat "$STDIN_FILE" >&3
else
  "$@" &
  pid=$!
fi
n=0
until ls -A | grep -q -e "$pattern" || [ $n -ge 200 ]; do
  sleep 0.1
  n=$((n + 1))
done
kill -"$sig" "$pid"
wait "$pid"
echo "status $?"
exec 3>&-
rm -f in.fifo
ls -A | grep -e '^ok' -e '^\.ok' -e 'probe-' || echo "nothing left"
