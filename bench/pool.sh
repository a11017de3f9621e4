# A pool of background jobs for the bench scripts (sourced): `pool_add CMD ARGS...` starts one and, when
# POOL_SIZE (default 2: one per core) are running, waits for any of them to end; `wait` after the last.
pool_running=0
pool_add() {
  "$@" &
  pool_running=$((pool_running + 1))
  if ((pool_running >= ${POOL_SIZE:-2})); then
    wait -n || true
    pool_running=$((pool_running - 1))
  fi
}
