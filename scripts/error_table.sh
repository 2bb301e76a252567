#!/usr/bin/env bash
# Runs every bad-input and failure case of the command line and prints a Markdown table of
# what the program says and its exit code. Usage: scripts/error_table.sh [path/to/contact-rrt]
set -u
bin=${1:-target/release/contact-rrt}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
pend=models/pendulum_shelf.xml
variant() { # name, sed expression
  sed "$2" "$pend" > "$tmp/$1.xml"
  echo "$tmp/$1.xml"
}
touch "$tmp/file"
row() { # description, args...
  local what=$1; shift
  local err code
  err=$("$bin" "$@" 2>&1 >/dev/null | tr '\n' ' ' | sed "s|$tmp/||g; s/|/\\\\|/g")
  code=${PIPESTATUS[0]}
  "$bin" "$@" >/dev/null 2>&1; code=$?
  printf '| %s | %s | `%s` |\n' "$what" "$code" "$err"
}
echo '| case | exit | stderr |'
echo '|---|---|---|'
row "scene path does not exist" plan models/none.xml
row "scene path is a directory" plan models
row "non-XML file" plan tests/fixtures/not_xml.txt
row "XML that is not MJCF" plan tests/fixtures/not_mjcf.xml
row "MJCF compile error" plan tests/fixtures/bad_attribute.xml
row "no planning metadata" plan tests/fixtures/stack_overflow.xml
row "metadata names a missing site" plan "$(variant site 's/data="tip"/data="nose"/')"
row "metadata names a missing actuator" plan "$(variant act 's/data="act_x act_z"/data="act_x act_y"/')"
row "metadata names a missing geom" plan "$(variant geom 's/data="shelf"/data="table"/')"
row "wrong number of values" plan "$(variant count 's/data="-0.5 0.75"/data="-0.5 0.75 1"/')"
row "inverted bounds" plan "$(variant inv 's/data="-0.8 0.6 1.5 1.8"/data="1.5 0.6 -0.8 1.8"/')"
row "start inside an obstacle" plan "$(variant s1 's/data="-0.5 0.75"/data="0.6 0.7"/')"
row "start inside region C" plan "$(variant s2 's/data="-0.5 0.75"/data="0.6 1.1"/')"
row "goal tip on no obstacle surface" plan $pend --goal 0.6,1.0
row "goal beyond the part's reach from any reachable state" plan $pend --goal 5,0.8
row "goal tip too far from X_a(g)" plan $pend --goal 0.45,0.8 --goal-base 1.2,1.3
row "NaN" plan $pend --tolerance nan
row "infinity" plan $pend --tolerance inf
row "negative where positive" plan $pend --time-limit -1
row "--threads 0" plan $pend --threads 0
row "--trials 0" bench $pend --trials 0
row "malformed --goal" plan $pend --goal 0.7
row "data cannot be allocated" plan "$(variant huge 's|<size nconmax="20" njmax="60"/>|<size nconmax="20" njmax="60" nuserdata="2000000000"/>|')"
row "MuJoCo fatal error in every rollout (stack)" plan "$(variant stack 's|<size nconmax="20" njmax="60"/>|<size nconmax="20" njmax="60" nstack="70"/>|')"
row "unstable during rollouts" plan "$(variant stiff 's|rgba="0.8 0.3 0.3 1"/>|rgba="0.8 0.3 0.3 1" solref="-1e12 -1"/>|')"
row "tiny --time-limit on a hard goal" plan models/ur5_paper_shelf.xml --goal 0.66,0.2 --time-limit 0.3
row "--out unwritable" plan $pend --out "$tmp/file/out"
