#!/usr/bin/env bash
# Installs every build and test dependency of pipeflow from Debian 12 packages.
#
#   deploy/install-deps.sh              build and test dependencies
#   deploy/install-deps.sh --bench      also LIGGGHTS 3.8 and LAMMPS (lmp), for bench/compare_liggghts.sh
#
# Idempotent and non-interactive: when every package is already installed it returns at once without
# touching apt. Needs root (or sudo) only when something is missing.
set -euo pipefail

packages=(
  cmake g++ make pkg-config
  libeigen3-dev
  libprotobuf-dev protobuf-compiler
  libgrpc++-dev protobuf-compiler-grpc
  libhdf5-dev
  libsqlite3-dev
  libspdlog-dev           # the log lines of server and worker: time, level, rotation by size
  libcli11-dev
  libgtest-dev libgmock-dev
  libbenchmark-dev
  libplplot-dev plplot-driver-cairo
  libcpp-httplib-dev      # pipeflow-server --http: the status page (a library, libcpp-httplib, with OpenSSL)
  curl chromium           # tests/service/status_page*_test.sh: the page's JSON, and the page in a headless browser
  openssl                 # deploy/credentials.sh, the TLS tests
  help2man man-db         # the man pages (cmake/man_pages.cmake); man -l reads them in tests/install/
  dpkg-dev                # dpkg-shlibdeps: the .deb's Depends (cpack -G DEB, tests/install/deb_test.sh)
  hdf5-tools jq           # h5diff, h5dump: run files compared bit for bit; jq: the client's JSON, in the bash tests
  clang libclang-rt-14-dev libomp-14-dev  # tests/fuzz/: libFuzzer, clang's sanitizers and OpenMP (deploy/test.sh)
  slurm-wlm munge         # tests/slurm/: a private single-node Slurm (deploy/slurm/)
  python3-h5py python3-numpy python3-matplotlib  # examples/python/: run files in numpy, phi(t, z) in matplotlib
  python3-grpcio python3-protobuf  # examples/python/submit_sweep.py (its stubs: protobuf-compiler-grpc)
  # tests/runfile/xdmf_test.sh: ParaView's own XDMF readers, importable from python3. Debian 12's VTK 9.1
  # (python3-vtk9) is built without them, and conflicts with this package.
  python3-paraview
)

for arg in "$@"; do
  case "$arg" in
    --bench) packages+=(liggghts lammps) ;;
    -h|--help) sed -n '2,9p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "install-deps.sh: unknown option '$arg' (allowed: --bench, --help)" >&2; exit 2 ;;
  esac
done

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed'; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps.sh: all ${#packages[@]} packages already installed"
  exit 0
fi

sudo=()
if [ "$(id -u)" -ne 0 ]; then
  sudo=(sudo)
fi

echo "install-deps.sh: installing ${missing[*]}"
apt=("${sudo[@]}" env DEBIAN_FRONTEND=noninteractive apt-get -q -o Dpkg::Use-Pty=0)
"${apt[@]}" update
"${apt[@]}" install -y --no-install-recommends "${missing[@]}"
