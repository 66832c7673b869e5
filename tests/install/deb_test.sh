#!/usr/bin/env bash
# deb_test.sh CPACK BUILD WORK CONSUMER_TEST CMAKE CXX VERSION [LINK_FLAGS]: makes the .deb packages of BUILD in WORK
# with `cpack -G DEB`, checks their control fields and contents, unpacks both into WORK/root (without
# installing them) and runs the unpacked programs and the consumer built against the unpacked tree.
set -euo pipefail
cpack="$1" build="$2" work="$3" consumer_test="$4" cmake="$5" cxx="$6" version="$7" link_flags="${8:-}"
source "$(dirname "${BASH_SOURCE[0]}")/../support/test_helpers.sh"

rm -rf "$work"
mkdir -p "$work"
(cd "$build" && "$cpack" -G DEB -B "$work") > "$work/cpack.log" 2>&1 || { cat "$work/cpack.log"; fail "cpack failed"; }
programs="$work/pipeflow_${version}_$(dpkg --print-architecture).deb"
development="$work/pipeflow-dev_${version}_$(dpkg --print-architecture).deb"
[ -f "$programs" ] && [ -f "$development" ] || fail "cpack made $(ls "$work"/*.deb)"

field() { dpkg-deb -f "$1" "$2"; }
[ "$(field "$programs" Package)" = pipeflow ] || fail "the programs' package is $(field "$programs" Package)"
[ "$(field "$development" Package)" = pipeflow-dev ] || fail "the library's package is $(field "$development" Package)"
[ "$(field "$programs" Version)" = "$version" ] || fail "the package version is $(field "$programs" Version)"
[ -n "$(field "$programs" Maintainer)" ] || fail "no Maintainer"
# The runtime packages of what the programs link, found by dpkg-shlibdeps, and PLplot's cairo driver.
depends="$(field "$programs" Depends)"
for library in libgrpc++ libprotobuf libhdf5 libsqlite3 libplplot libgomp1 plplot-driver-cairo; do
  grep -q "$library" <<< "$depends" || fail "Depends lacks $library: $depends"
done
grep -q libeigen3-dev <<< "$(field "$development" Depends)" || fail "pipeflow-dev does not depend on libeigen3-dev"

contents="$(dpkg-deb -c "$programs"; dpkg-deb -c "$development")"
for file in usr/bin/pipeflow usr/bin/pipeflow-server usr/bin/pipeflow-worker usr/share/man/man1/pipeflow.1.gz \
            usr/share/pipeflow/proto/pipeflow/v1/service.proto usr/lib/libpipeflow_dem.a \
            usr/include/pipeflow/dem/simulation.h usr/lib/cmake/pipeflow/pipeflowConfig.cmake; do
  grep -q "\./$file\$" <<< "$contents" || fail "the packages do not hold /$file"
done

dpkg-deb -x "$programs" "$work/root"
dpkg-deb -x "$development" "$work/root"
out="$("$work/root/usr/bin/pipeflow-worker" --version)"
[[ "$out" == "pipeflow-worker $version "* ]] || fail "the unpacked pipeflow-worker --version printed '$out'"
bash "$consumer_test" "$cmake" "$work/root/usr" "$work/consumer" "$cxx" "$version" "$link_flags"
log "pipeflow and pipeflow-dev $version: fields, contents, the programs and the consumer as unpacked"
