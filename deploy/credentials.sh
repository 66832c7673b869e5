#!/usr/bin/env bash
# Credentials for a pipeflow-server that others reach over the network, in one step: a CA, a server key
# and certificate for the names given, a client token and a worker token. Prints the command lines of
# the server, of a worker and of the client that use them.
#
#   deploy/credentials.sh [--port PORT] [--data DATA] DIR NAME...
#
# NAME: each DNS name or IP address by which clients and workers reach the server (the certificate's
# subject alternative names; the first is also its common name and the address printed). PORT: the
# server's port (50051). DATA: the server's data directory in the printed line (~/pipeflow-data).
#
# DIR is created with mode 0700 and gets, each with mode 0600:
#   ca.pem        the CA certificate: workers and clients verify the server by it (--tls-ca)
#   server.pem    the server's certificate, signed by the CA, 825 days (--tls-cert)
#   server.key    its private key (--tls-key)
#   client.token  the secret that opens everything (server --token-file; pipeflow --token-file)
#   worker.token  the secret that opens the workers' service only (server --worker-token-file;
#                 pipeflow-worker serve --token-file)
# The CA's own key is deleted once it has signed: for other names, make new credentials. Nothing is
# overwritten: the script refuses a DIR that already holds any of these files. The three programs refuse
# a token file that its group or others may read.
set -euo pipefail

usage() { sed -n '2,22p' "$0" | sed 's/^# \{0,1\}//'; }
die() { echo "credentials.sh: $*" >&2; exit 2; }

port=50051
# shellcheck disable=SC2088 # printed as is, for the shell that runs the line to expand
data_arg='~/pipeflow-data'
while [ $# -gt 0 ]; do
  case "$1" in
    --port) [ $# -ge 2 ] || die "--port needs a value"; port="$2"; shift 2 ;;
    --data) [ $# -ge 2 ] || die "--data needs a value"; data_arg="$(printf '%q' "$2")"; shift 2 ;;
    -h|--help) usage; exit 0 ;;
    --) shift; break ;;
    -*) die "unknown option '$1' (see --help)" ;;
    *) break ;;
  esac
done
[ $# -ge 2 ] || { usage >&2; exit 2; }
dir="$1"
shift
if ! [[ "$port" =~ ^[0-9]+$ ]] || [ "$port" -lt 1 ] || [ "$port" -gt 65535 ]; then
  die "--port $port is not a port number"
fi
command -v openssl >/dev/null || die "openssl is not installed (deploy/install-deps.sh installs it)"

# The subject alternative names: IP: for addresses, DNS: for names.
sans=()
for name in "$@"; do
  if [[ "$name" =~ ^[0-9]{1,3}(\.[0-9]{1,3}){3}$ || "$name" == *:* ]]; then
    sans+=("IP:$name")
  elif [[ "$name" =~ ^[A-Za-z0-9*]([A-Za-z0-9.*-]*[A-Za-z0-9])?$ ]]; then
    sans+=("DNS:$name")
  else
    die "'$name' is neither a DNS name nor an IP address"
  fi
done
first="$1"
host="$first"
[[ "$first" == *:* ]] && host="[$first]"  # IPv6 in an address

files=(ca.pem server.pem server.key client.token worker.token)
for file in "${files[@]}" ca.key; do
  [ ! -e "$dir/$file" ] || die "$dir/$file exists; not overwriting credentials (remove $dir or choose another DIR)"
done

umask 077
mkdir -p "$dir"
chmod 0700 "$dir"
dir="$(cd "$dir" && pwd)"
work="$(mktemp -d "$dir/.credentials.XXXXXX")"
trap 'rm -rf "$work"' EXIT

san_list="$(IFS=,; echo "${sans[*]}")"
openssl_quiet() { "$@" 2>"$work/openssl.log" || { cat "$work/openssl.log" >&2; die "openssl failed: $*"; }; }

# The CA: an EC P-256 key and a self-signed certificate that may sign server certificates only.
openssl_quiet openssl req -x509 -new -newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -nodes \
  -keyout "$work/ca.key" -out "$work/ca.pem" -days 3650 -subj "/CN=pipeflow CA for $first" \
  -addext "basicConstraints=critical,CA:TRUE,pathlen:0" -addext "keyUsage=critical,keyCertSign,cRLSign"
# The server: its key, a request and the certificate the CA signs for the names.
openssl_quiet openssl req -new -newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -nodes \
  -keyout "$work/server.key" -out "$work/server.csr" -subj "/CN=$first"
cat >"$work/server.ext" <<EOF
basicConstraints=critical,CA:FALSE
keyUsage=critical,digitalSignature,keyEncipherment
extendedKeyUsage=serverAuth
subjectAltName=$san_list
EOF
openssl_quiet openssl x509 -req -in "$work/server.csr" -CA "$work/ca.pem" -CAkey "$work/ca.key" \
  -CAcreateserial -out "$work/server.pem" -days 825 -extfile "$work/server.ext"
openssl_quiet openssl verify -CAfile "$work/ca.pem" "$work/server.pem" >/dev/null
openssl rand -hex 32 >"$work/client.token"
openssl rand -hex 32 >"$work/worker.token"

for file in "${files[@]}"; do
  chmod 0600 "$work/$file"
  mv "$work/$file" "$dir/$file"
done

q() { printf '%q' "$1"; }
cat <<EOF
credentials.sh: wrote $dir: ca.pem, server.pem and server.key for ${sans[*]}, client.token, worker.token

The server, on $first (every interface; --listen $host:$port for one):
  pipeflow-server --data $data_arg --listen 0.0.0.0:$port --tls-cert $(q "$dir/server.pem") --tls-key $(q "$dir/server.key") --token-file $(q "$dir/client.token") --worker-token-file $(q "$dir/worker.token")

A worker (elsewhere: copy ca.pem and worker.token there, mode 0600):
  pipeflow-worker serve --server $host:$port --tls-ca $(q "$dir/ca.pem") --token-file $(q "$dir/worker.token")

The client (elsewhere: copy ca.pem and client.token there, mode 0600):
  export PIPEFLOW_SERVER=$host:$port
  pipeflow --tls-ca $(q "$dir/ca.pem") --token-file $(q "$dir/client.token") jobs
EOF
