#!/bin/sh
# Fails when an option that TOOL --help prints has no "=item B<--option>" in the man page POD.
tool=$1 pod=$2
missing=0
for opt in $("$tool" --help | grep -o -e '--[a-z][a-z0-9-]*' | sort -u); do
  grep -q -e "^=item .*B<$opt>" "$pod" || { echo "$opt is in --help but not in $pod"; missing=1; }
done
exit $missing
