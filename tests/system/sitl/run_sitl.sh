#!/usr/bin/env bash
# One ArduCopter SITL scenario (docs/autopilot.md): starts the real SITL from shared/ardupilot in
# a fresh working directory as instance N (ports 5760+10N...; the second port 5762+10N stays
# free for an observer), runs `deckhand sitl` against it and checks the touchdown.
#   run_sitl.sh DECKHAND SITL_DIR PROJECT_DIR INSTANCE MAX_TOUCHDOWN_M -- deckhand-sitl-args...
# SITL_DIR empty or missing: exit 77 (ctest reports the test skipped), or 1 under CI (CI=true or
# DECKHAND_REQUIRE_SITL=1), where the SITL must be there. The SITL is killed on every exit.
set -euo pipefail
deckhand=$1 sitl_dir=$2 project=$3 instance=$4 max_m=$5
shift 5
[[ ${1:-} == -- ]] && shift
# $DECKHAND_SHARED_DIR at test time wins over what CMake found at configure time.
if [[ -n ${DECKHAND_SHARED_DIR:-} && -x $DECKHAND_SHARED_DIR/ardupilot/arducopter ]]; then
  sitl_dir=$DECKHAND_SHARED_DIR/ardupilot
fi
if [[ -z $sitl_dir || ! -x $sitl_dir/arducopter ]]; then
  echo "run_sitl: no ArduCopter SITL (shared/ardupilot/arducopter above the source tree, or" \
       "\$DECKHAND_SHARED_DIR/ardupilot); looked in '${sitl_dir}'"
  if [[ ${CI:-} == true || ${DECKHAND_REQUIRE_SITL:-} == 1 ]]; then exit 1; fi
  exit 77
fi
work=$(mktemp -d "${TMPDIR:-/tmp}/deckhand-sitl.XXXXXX")
sitl_pid=
cleanup() {
  if [[ -n $sitl_pid ]]; then
    kill "$sitl_pid" 2>/dev/null || true
    wait "$sitl_pid" 2>/dev/null || true
  fi
  rm -rf "$work"
}
trap cleanup EXIT
trap 'exit 143' TERM INT
port=$((5760 + 10 * instance))
cd "$work"
# Boot at 10x (the EKF needs ~40 s of simulated time to use GPS); deckhand sets SIM_SPEEDUP for
# the flight itself (--speedup).
"$sitl_dir/arducopter" --model + --speedup 10 -I"$instance" -w \
  --defaults "$sitl_dir/copter.parm,$sitl_dir/precland.parm,$project/config/autopilot/sitl-precland.parm" \
  --home -35.363261,149.165230,584,353 > sitl.log 2>&1 &
sitl_pid=$!
start=$(date +%s)
set +e
"$deckhand" sitl --autopilot "tcp:127.0.0.1:$port" "$@" 2>&1 | tee deckhand.log
rc=${PIPESTATUS[0]}
set -e
echo "run_sitl: deckhand sitl exit $rc after $(( $(date +%s) - start )) s"
if [[ $rc -ne 0 ]]; then
  echo "run_sitl: SITL log tail:"; tail -20 sitl.log
  exit 1
fi
# The diagnostics that tell the sensor's share of the touchdown from the autopilot's
# (docs/autopilot.md, "Where the centimetres come from").
for line in "vision vs truth at capture:" "autopilot attitude vs truth in LAND:" "sitl: descent at"; do
  if ! grep -q "$line" deckhand.log; then
    echo "run_sitl: no '$line' line printed"; exit 1
  fi
done
touchdown=$(sed -n 's/^touchdown_m=//p' deckhand.log | tail -1)
if [[ -z $touchdown ]]; then
  echo "run_sitl: no touchdown figure printed"; exit 1
fi
if awk -v t="$touchdown" -v m="$max_m" 'BEGIN { exit !(t <= m) }'; then
  echo "run_sitl: touchdown ${touchdown} m from the target centre (limit ${max_m} m): ok"
else
  echo "run_sitl: touchdown ${touchdown} m from the target centre: beyond the limit ${max_m} m"
  exit 1
fi
