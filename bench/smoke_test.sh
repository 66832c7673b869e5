#!/usr/bin/env bash
# A quick check that the LIGGGHTS and LAMMPS comparisons still fit together, in three parts (three ctests):
#   pipeflow  the converter prepares the benchmark scenes, pipeflow-worker accepts the scenes it writes and
#             runs them, and a model LIGGGHTS cannot run is refused with exit code 2 (bench_smoke_pipeflow);
#   liggghts  LIGGGHTS runs bench/liggghts/pipe.in on the data the converter writes (bench_smoke_liggghts);
#   lammps    LAMMPS runs bench/lammps/pipe.in on it, and its restitution at 1 m/s is 0.5 (bench_smoke_lammps).
# A peer's part exits 77 (ctest: skipped) when that peer is not installed: only
# `deploy/install-deps.sh --bench` installs LIGGGHTS and LAMMPS.
#
#   bench/smoke_test.sh CONVERTER WORKER WORKDIR pipeflow|liggghts|lammps
set -euo pipefail

convert="$1" worker="$2" work="$3" part="$4"
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
steps=20
mkdir -p "$work"

skip() { echo "SKIP: $1 is not installed (deploy/install-deps.sh --bench installs it)"; exit 77; }

# convert NAME [--lammps]: the converter's data, variables and pipeflow scene for bench/scenes/NAME.scene.
convert() {
  local name="$1"
  shift
  "$convert" "$root/bench/scenes/$name.scene" --steps "$steps" --random "$@" \
    --data "$work/$name.data" --vars "$work/$name.vars" --scene "$work/$name.scene"
}

# expect_loop NAME LOG: the peer's log says it ran the steps.
expect_loop() {
  grep -q "^Loop time of .* for $steps steps" "$2" || { echo "$1 did not run $steps steps" >&2; cat "$2" >&2; exit 1; }
}

case "$part" in
  pipeflow)
    for name in pipe_df3.5 pipe_df3.5_helix pipe_df3.5_paper; do
      if [ "$name" = pipe_df3.5_paper ]; then convert "$name" --lammps; else convert "$name"; fi
      "$worker" run "$work/$name.scene" --out "$work/$name.h5" --json >"$work/$name.json" 2>/dev/null
      grep -q "\"steps\":[[:space:]]*\"$steps\"" "$work/$name.json" || { echo "pipeflow did not run $steps steps" >&2; exit 1; }
    done
    # The paper's viscoelastic model has no LIGGGHTS counterpart: refused as a bad scene.
    set +e
    "$convert" "$root/examples/df3.5-helix25-short.scene" --steps "$steps" --random \
      --data "$work/x.data" --vars "$work/x.vars" --scene "$work/x.scene" 2>"$work/refused.txt"
    rc=$?
    set -e
    [ "$rc" -eq 2 ] && grep -q "material.normal_damping" "$work/refused.txt" ||
      { echo "expected exit 2 naming material.normal_damping, got $rc" >&2; cat "$work/refused.txt" >&2; exit 1; }
    ;;
  liggghts)
    command -v liggghts >/dev/null || skip liggghts
    for name in pipe_df3.5 pipe_df3.5_helix; do
      convert "$name"
      (cd "$work" && liggghts -in "$root/bench/liggghts/pipe.in" -log none -echo none \
        -var data "$name.data" -var vars "$name.vars" -var steps "$steps" >"$name.liggghts.log" 2>&1)
      expect_loop LIGGGHTS "$work/$name.liggghts.log"
    done
    ;;
  lammps)
    lmp="$(command -v lmp || command -v lmp_serial || true)"
    [ -n "$lmp" ] || skip "lmp (LAMMPS)"
    name=pipe_df3.5_paper
    convert "$name" --lammps
    (cd "$work" && "$lmp" -nocite -in "$root/bench/lammps/pipe.in" -log none -echo none \
      -var data "$name.data" -var vars "$name.vars" -var steps "$steps" >"$name.lammps.log" 2>&1)
    expect_loop LAMMPS "$work/$name.lammps.log"
    # Its constants: e = 0.5 at 1 m/s particle-particle and against a flat wall (docs/physics.md §12.1).
    (cd "$work" && "$lmp" -nocite -in "$root/bench/lammps/restitution.in" -log none -echo none \
      -var vars "$name.vars" >"$name.restitution.log" 2>&1)
    awk '/^restitution at 1 m\/s/ { n++; if ($6 + 0 < 0.498 || $6 + 0 > 0.501 || $9 + 0 < 0.498 ||
        $9 + 0 > 0.501) bad = 1 } END { exit !(n == 1 && !bad) }' "$work/$name.restitution.log" ||
      { echo "LAMMPS restitution not 0.5 at 1 m/s" >&2; cat "$work/$name.restitution.log" >&2; exit 1; }
    ;;
  *)
    echo "smoke_test.sh: unknown part '$part' (allowed: pipeflow, liggghts, lammps)" >&2
    exit 2
    ;;
esac
echo "bench smoke test ($part) passed"
