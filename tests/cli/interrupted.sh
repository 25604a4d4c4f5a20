#!/bin/sh
# interrupted.sh SIGNAL TARGET COMMAND...: runs COMMAND in the background, waits (up to 20 s)
# until its hidden temporary for TARGET exists (".TARGET.XXXXXX.ext", AtomicOutput), sends it
# SIGNAL, and prints the exit status it died with and what is left of TARGET and its temporary.
set -u
sig=$1 target=$2
shift 2
"$@" &
pid=$!
n=0
until ls -A | grep -q "^\.$target\." || [ $n -ge 200 ]; do
  sleep 0.1
  n=$((n + 1))
done
kill -"$sig" "$pid"
wait "$pid"
echo "status $?"
ls -A | grep -e "^$target" -e "^\.$target\." || echo "nothing left"
