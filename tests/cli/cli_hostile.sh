# Hostile files (sourced by run_cli_tests.sh): issue 20, bounded reading. A header announcing 2e9 vertices, a
# gzip bomb of 1 GB and a PLY whose face list points past its vertices each get a clear error naming the file,
# exit 1, within 100 MB of resident memory (measured by GNU time; the seconds are quoted in docs/formats.md).
printf 'OFF\n2000000000 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n' > "$T/h_huge.off"
printf 'ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n' > "$T/h_past.ply"
python3 -c "
import gzip
with gzip.open('$T/h_bomb.off.gz', 'wb', 9) as f:
    f.write(b'OFF\n3 1 0\n')
    z = b' ' * (1 << 20)
    for i in range(1024): f.write(z)"
for spec in "h_huge.off:truncated or forged header" "h_bomb.off.gz:gzip bomb" "h_past.ply:out of range"; do
  f=${spec%%:*} why=${spec#*:}
  for cmd in info embed; do
    extra=()
    [[ $cmd == embed ]] && extra=("$T/h_out.off" --key k --robust-text x)
    /usr/bin/time -f '%M' -o "$T/h_rss.txt" "$HWM" $cmd "$T/$f" "${extra[@]}" > /dev/null 2> "$T/h_err.txt"; rc=$?
    rss=$(tail -1 "$T/h_rss.txt")
    check "hostile $f ($cmd): exit 1, names the file and '$why'" \
      test $rc -eq 1 -a -n "$(grep -F "$T/$f: " "$T/h_err.txt" | grep -F "$why")"
    check "hostile $f ($cmd): under 100 MB resident (${rss} KB)" test "$rss" -lt 102400
  done
done
check "hostile: nothing was written" test ! -e "$T/h_out.off"
