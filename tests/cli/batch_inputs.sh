# Sourced by the batch tests (test_batch.sh, test_batch_recipes.sh, test_slurm_array.sh): a failure message, small
# inputs and the options that keep their runs to about a second.
fail() {
  echo "FAILED: $*" >&2
  exit 1
}

# An octahedron (closed, outward oriented) scaled by s and moved by dx; with nf < 8 faces it is open.
octahedron() {  # s dx [nf]
  awk -v s="$1" -v dx="$2" -v nf="${3:-8}" 'BEGIN {
    print "OFF"; print "6 " nf " 0"
    split("1 0 0 -1 0 0 0 1 0 0 -1 0 0 0 1 0 0 -1", c, " ")
    for (i = 0; i < 6; ++i) print c[3 * i + 1] * s + dx, c[3 * i + 2] * s, c[3 * i + 3] * s
    split("0 2 4 2 1 4 1 3 4 3 0 4 2 0 5 1 2 5 3 1 5 0 3 5", f, " ")
    for (i = 0; i < nf; ++i) print 3, f[3 * i + 1], f[3 * i + 2], f[3 * i + 3]
  }'
}

# Two octahedra in DIR (a.off, and b.off scaled and moved) and DIR/list.txt naming both.
two_inputs() {  # DIR
  octahedron 1 0 > "$1/a.off"
  octahedron 0.5 2 > "$1/b.off"
  printf '%s\n' "$1/a.off" "$1/b.off" > "$1/list.txt"
}

quick=(--backend levelset --ls-resolution 16 --ls-original-resolution 16 --leaves 2 --max-steps 1 --sphericity 1e-9
       --no-pictures)

threads() { /usr/bin/python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["threads"])' "$1"; }
