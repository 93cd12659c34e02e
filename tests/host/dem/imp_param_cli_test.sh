#!/usr/bin/env bash
# `imp param` end to end: help, a good run (CSV content), and clear messages for bad input.
# usage: imp_param_cli_test.sh /path/to/imp
set -u
IMP="$1"
DIR="$(mktemp -d)"
trap 'rm -rf "$DIR"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

# expect <exit code> <substring of stderr+stdout> -- <imp args...>
expect() {
  local code="$1" text="$2"; shift 3
  local out rc
  out="$("$IMP" "$@" 2>&1)"; rc=$?
  [ "$rc" -eq "$code" ] || fail "imp $*: exit $rc, expected $code; output: $out"
  case "$out" in *"$text"*) ;; *) fail "imp $*: output lacks '$text': $out" ;; esac
}

# A square pyramid without its base (apex = vertex 0), counter-clockwise from outside.
printf 'OFF\n5 4 0\n0 0 1\n1 0 0\n0 1 0\n-1 0 0\n0 -1 0\n3 0 1 2\n3 0 2 3\n3 0 3 4\n3 0 4 1\n' \
  > "$DIR/pyramid.off"
# Two separate triangles.
printf 'OFF\n6 2 0\n0 0 0\n1 0 0\n0 1 0\n5 0 0\n6 0 0\n5 1 0\n3 0 1 2\n3 3 4 5\n' > "$DIR/two.off"
# Three faces on one edge.
printf 'OFF\n5 3 0\n0 0 0\n1 0 0\n0 1 0\n0 -1 0\n0 0 1\n3 0 1 2\n3 1 0 3\n3 0 1 4\n' > "$DIR/fin.off"
printf 'OFF\n3 1 0\n0 0 0\n1 0 0\n' > "$DIR/short.off"

expect 0 "usage: imp param" -- param --help
expect 1 "--mesh FILE is required" -- param --seed 0 --radius 1
expect 1 "--radius R is required" -- param --mesh "$DIR/pyramid.off" --seed 0
expect 1 "is not a number" -- param --mesh "$DIR/pyramid.off" --seed 0 --radius abc
expect 1 "must be positive" -- param --mesh "$DIR/pyramid.off" --seed 0 --radius -2
expect 1 "must not be negative" -- param --mesh "$DIR/pyramid.off" --seed -1 --radius 1
expect 1 "unknown option '--frobnicate'" -- param --frobnicate
expect 1 "has 5 vertices" -- param --mesh "$DIR/pyramid.off" --seed 9 --radius 1
expect 1 "missing.off: cannot open" -- param --mesh "$DIR/missing.off" --seed 0 --radius 1
expect 1 "short.off" -- param --mesh "$DIR/short.off" --seed 0 --radius 1
expect 1 "not connected" -- param --mesh "$DIR/two.off" --seed 0 --radius 1
expect 1 "non-manifold edge" -- param --mesh "$DIR/fin.off" --seed 0 --radius 1
expect 1 "three comma-separated" -- param --mesh "$DIR/pyramid.off" --seed 0 --radius 1 --axis 1,0
expect 1 "cannot open" -- param --mesh "$DIR/pyramid.off" --seed 0 --radius 1 --out "$DIR/no/such/dir/uv.csv"

expect 0 "5 of 5 vertices" -- param --mesh "$DIR/pyramid.off" --seed 0 --radius inf --out "$DIR/uv.csv"
[ "$(head -1 "$DIR/uv.csv")" = "vertex,u,v,distance" ] || fail "CSV header: $(head -1 "$DIR/uv.csv")"
[ "$(wc -l < "$DIR/uv.csv")" -eq 6 ] || fail "CSV rows: $(cat "$DIR/uv.csv")"
grep -q '^0,0,0,0$' "$DIR/uv.csv" || fail "seed row missing: $(cat "$DIR/uv.csv")"
# Every base vertex is one slant edge (sqrt 2) from the apex; on so coarse a mesh (normals
# tilted 45° at the rim) the DEM estimate lies within about 20 % of it.
awk -F, 'NR > 2 { if ($4 < 1.10 || $4 > 1.50) { print "distance " $4; exit 1 } }' "$DIR/uv.csv" \
  || fail "distances: $(cat "$DIR/uv.csv")"
# A radius below the slant edge keeps the seed only.
expect 0 "1 of 5 vertices" -- param --mesh "$DIR/pyramid.off" --seed 0 --radius=0.5 --out "$DIR/uv2.csv"
echo "imp param CLI: all checks passed"
