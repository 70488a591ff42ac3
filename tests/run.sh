#!/usr/bin/env bash
# The whole test suite, as `make test` runs it: lint, the services the integration tests need
# (a real PostgreSQL and Redis — the machine's own when they answer, throwaway ones started here
# from the installed server binaries otherwise), the browser (Debian's chromium), then pytest.
set -euo pipefail
cd "$(dirname "$0")/.."
VENV=${VENV:-.venv}
export PATH="$PWD/$VENV/bin:$PATH"
export NUMBA_CACHE_DIR="${NUMBA_CACHE_DIR:-$PWD/.venv/numba-cache}"
ART="$PWD/test-artifacts"; mkdir -p "$ART"
RUNDIR=$(mktemp -d /tmp/kerf-test.XXXXXX)
pg_as=(sh -c)
cleanup() {
  if [ -f "$RUNDIR/pg/postmaster.pid" ]; then "${pg_as[@]}" "'$PG_BIN/pg_ctl' -D '$RUNDIR/pg' -m immediate stop" >/dev/null 2>&1 || true; fi
  if [ -f "$RUNDIR/redis.pid" ]; then kill "$(cat "$RUNDIR/redis.pid")" 2>/dev/null || true; fi
  rm -rf "$RUNDIR"
}
trap cleanup EXIT

echo "== lint (ruff)"
ruff check .
ruff format --check .

# --- the browser -------------------------------------------------------------------------
if [ ! -x /usr/bin/chromium ]; then
  if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null; then
    echo "== installing Debian chromium for the browser tests"
    (apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium) >"$RUNDIR/apt.log" 2>&1 \
      || { cat "$RUNDIR/apt.log"; echo "could not install chromium"; exit 1; }
  else
    echo "The browser tests need Debian's chromium: run 'apt-get install chromium' as root."; exit 1
  fi
fi
export KERF_TEST_CHROMIUM=/usr/bin/chromium

# --- PostgreSQL --------------------------------------------------------------------------
PG_BIN=$(dirname "$(command -v pg_ctl 2>/dev/null || ls /usr/lib/postgresql/*/bin/pg_ctl 2>/dev/null | tail -1 || echo /nonexistent/pg_ctl)")
if [ -z "${KERF_TEST_DATABASE_URL:-}" ]; then
  if command -v pg_isready >/dev/null && pg_isready -q -h 127.0.0.1 -p 5432 \
     && psql -h 127.0.0.1 -U postgres -d postgres -tAc 'select 1' >/dev/null 2>&1; then
    psql -h 127.0.0.1 -U postgres -d postgres -tAc "select 1 from pg_database where datname='kerf_test'" | grep -q 1 \
      || psql -h 127.0.0.1 -U postgres -d postgres -qc 'create database kerf_test' >/dev/null
    export KERF_TEST_DATABASE_URL="postgresql+psycopg://postgres@127.0.0.1:5432/kerf_test"
    echo "== PostgreSQL: the machine's server on :5432"
  elif [ -x "$PG_BIN/initdb" ]; then
    echo "== PostgreSQL: starting a throwaway server on :55432"
    mkdir -p "$RUNDIR/pg"
    # initdb refuses to run as root: use the postgres (or nobody) account then
    if [ "$(id -u)" = 0 ]; then
      PGOWNER=$(id -u postgres >/dev/null 2>&1 && echo postgres || echo nobody)
      chown "$PGOWNER" "$RUNDIR" "$RUNDIR/pg"; pg_as=(su -s /bin/sh "$PGOWNER" -c)
    fi
    "${pg_as[@]}" "'$PG_BIN/initdb' -D '$RUNDIR/pg' -U postgres -A trust" >/dev/null
    "${pg_as[@]}" "'$PG_BIN/pg_ctl' -D '$RUNDIR/pg' -o '-p 55432 -k /tmp -c listen_addresses=127.0.0.1' -l '$RUNDIR/pg.log' -w start" >/dev/null
    psql -h 127.0.0.1 -p 55432 -U postgres -d postgres -qc 'create database kerf_test' >/dev/null
    export KERF_TEST_DATABASE_URL="postgresql+psycopg://postgres@127.0.0.1:55432/kerf_test"
  else
    echo "The integration tests need PostgreSQL server binaries: apt-get install postgresql"; exit 1
  fi
fi

# --- Redis -------------------------------------------------------------------------------
if [ -z "${KERF_TEST_REDIS_URL:-}" ]; then
  if command -v redis-cli >/dev/null && redis-cli -h 127.0.0.1 -p 6379 ping 2>/dev/null | grep -q PONG; then
    export KERF_TEST_REDIS_URL="redis://127.0.0.1:6379/7"
    echo "== Redis: the machine's server on :6379 (db 7)"
  elif command -v redis-server >/dev/null; then
    echo "== Redis: starting a throwaway server on :56379"
    redis-server --port 56379 --bind 127.0.0.1 --save "" --appendonly no --daemonize yes \
      --pidfile "$RUNDIR/redis.pid" --dir "$RUNDIR" --logfile "$RUNDIR/redis.log"
    for _ in $(seq 50); do redis-cli -p 56379 ping 2>/dev/null | grep -q PONG && break; sleep 0.1; done
    export KERF_TEST_REDIS_URL="redis://127.0.0.1:56379/7"
  else
    echo "The integration tests need a Redis server: apt-get install redis-server"; exit 1
  fi
fi
export KERF_TEST_REDIS_BIN=$(command -v redis-server || true)
export KERF_TEST_PG_BIN="$PG_BIN"

echo "== pytest"
set +e
python -m pytest "$@"
rc=$?
set -e
# pytest's 5 means no test ran: that is a failure here, not a pass.
exit $rc
