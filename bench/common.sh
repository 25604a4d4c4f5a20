# Shared by the bench scripts (sourced): best wall time (s) and peak RSS (MB) of 3 runs of "$@",
# with the scratch file in $dir. The files named in $FRESH are removed before each run and the
# dirty pages written back (sync), untimed: replacing a 16k output cost ~0.5 s of the kernel's
# time to free the old file, and with a GiB of dirty pages the kernel's buffered writes ran 3–6×
# slower (dd of 277 MB: 0.17 s, then 1.06 s).
best() {
  b=999999; m=0
  for _ in 1 2 3; do
    [ -z "${FRESH:-}" ] || { rm -f $FRESH; sync; }
    /usr/bin/time -f '%e %M' -o "$dir/t" "$@" > /dev/null 2>&1 || true
    read -r s k < "$dir/t"
    b=$(awk -v a="$b" -v c="$s" 'BEGIN{print (c < a) ? c : a}')
    m=$k
  done
  echo "$b $((m / 1024))"
}
