#!/bin/bash
"$@" > /dev/null 2>&1 &
P=$!
t0=$(date +%s.%N)
while kill -0 $P 2>/dev/null; do
  r=$(grep VmRSS /proc/$P/status 2>/dev/null | awk '{print $2}')
  echo "$(echo "$(date +%s.%N) - $t0" | bc) $r"
  sleep 0.25
done
