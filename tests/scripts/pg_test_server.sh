#!/usr/bin/env bash
# A throwaway PostgreSQL server for the tests (issue 20): `start DIR` initdb's a cluster into
# DIR/data as an unprivileged user (uid 65534 through setpriv when run as root, as CI is),
# starts it on a Unix socket in DIR (no TCP port: listen_addresses=''), trust authentication
# (only the socket's folder gives access), and writes the connection string to DIR/url.
# `stop DIR` stops it and removes DIR. Tests read the string from $KEYPOSE_PG_URL (CTest
# fixture "pg", tests/CMakeLists.txt). Exit 1 with a message when PostgreSQL is not installed.
set -euo pipefail
cmd=${1:?usage: pg_test_server.sh start|stop DIR}
dir=${2:?usage: pg_test_server.sh start|stop DIR}
bin=$(ls -d /usr/lib/postgresql/*/bin 2>/dev/null | sort -V | tail -1 || true)
if [ -z "$bin" ] || [ ! -x "$bin/initdb" ]; then
  echo "pg_test_server: PostgreSQL server binaries not found (apt-get install postgresql-15)" >&2
  exit 1
fi
as_user=()
if [ "$(id -u)" -eq 0 ]; then
  as_user=(setpriv --reuid=65534 --regid=65534 --clear-groups)
fi
case "$cmd" in
start)
  if [ -f "$dir/data/postmaster.pid" ]; then
    "${as_user[@]}" "$bin/pg_ctl" -D "$dir/data" -m immediate stop >/dev/null 2>&1 || true
  fi
  rm -rf "$dir"
  mkdir -p "$dir"
  [ "$(id -u)" -eq 0 ] && chown 65534:65534 "$dir"
  chmod 700 "$dir"
  "${as_user[@]}" "$bin/initdb" -D "$dir/data" -U keypose --auth=trust -E UTF8 --no-instructions \
    >"$dir/initdb.log" 2>&1 || { cat "$dir/initdb.log" >&2; exit 1; }
  "${as_user[@]}" "$bin/pg_ctl" -D "$dir/data" -l "$dir/server.log" -w -t 30 \
    -o "-c listen_addresses='' -k $dir -c fsync=off -c max_connections=60" start >/dev/null \
    || { cat "$dir/server.log" >&2; exit 1; }
  echo "host=$dir user=keypose dbname=postgres" >"$dir/url"
  chmod 755 "$dir"  # the socket's folder: readable by the test processes (root or the user)
  echo "pg_test_server: started in $dir"
  ;;
stop)
  if [ -f "$dir/data/postmaster.pid" ]; then
    "${as_user[@]}" "$bin/pg_ctl" -D "$dir/data" -m fast -w stop >/dev/null || true
  fi
  rm -rf "$dir"
  ;;
*)
  echo "usage: pg_test_server.sh start|stop DIR" >&2
  exit 2
  ;;
esac
