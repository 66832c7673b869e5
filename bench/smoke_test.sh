#!/usr/bin/env bash
# A quick check (ctest: bench_smoke) that the LIGGGHTS and LAMMPS comparisons still fit together: the
# converter prepares the benchmark scenes, pipeflow-worker accepts the scene it writes and runs it,
# LIGGGHTS and LAMMPS (when installed) run bench/liggghts/pipe.in and bench/lammps/pipe.in on the data
# it writes, and a model LIGGGHTS cannot run is refused with exit code 2.
#
#   bench/smoke_test.sh CONVERTER WORKER WORKDIR
set -euo pipefail

convert="$1" worker="$2" work="$3"
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
steps=20
mkdir -p "$work"

for name in pipe_df3.5 pipe_df3.5_helix; do
  "$convert" "$root/bench/scenes/$name.scene" --steps "$steps" --random \
    --data "$work/$name.data" --vars "$work/$name.vars" --scene "$work/$name.scene"
  "$worker" run "$work/$name.scene" --out "$work/$name.h5" --json >"$work/$name.json" 2>/dev/null
  grep -q "\"steps\": \"$steps\"," "$work/$name.json" || { echo "pipeflow did not run $steps steps" >&2; exit 1; }
  if command -v liggghts >/dev/null; then
    (cd "$work" && liggghts -in "$root/bench/liggghts/pipe.in" -log none -echo none \
      -var data "$name.data" -var vars "$name.vars" -var steps "$steps" >"$name.liggghts.log" 2>&1)
    grep -q "^Loop time of .* for $steps steps" "$work/$name.liggghts.log" ||
      { echo "LIGGGHTS did not run $steps steps" >&2; cat "$work/$name.liggghts.log" >&2; exit 1; }
  else
    echo "liggghts not installed: its half skipped (deploy/install-deps.sh --bench)"
  fi
done

# The paper's model for LAMMPS (--lammps): the converter, pipeflow and bench/lammps/pipe.in.
name=pipe_df3.5_paper
"$convert" "$root/bench/scenes/$name.scene" --steps "$steps" --random --lammps \
  --data "$work/$name.data" --vars "$work/$name.vars" --scene "$work/$name.scene"
"$worker" run "$work/$name.scene" --out "$work/$name.h5" --json >"$work/$name.json" 2>/dev/null
grep -q "\"steps\": \"$steps\"," "$work/$name.json" || { echo "pipeflow did not run $steps steps" >&2; exit 1; }
lmp="$(command -v lmp || command -v lmp_serial || true)"
if [ -n "$lmp" ]; then
  (cd "$work" && "$lmp" -nocite -in "$root/bench/lammps/pipe.in" -log none -echo none \
    -var data "$name.data" -var vars "$name.vars" -var steps "$steps" >"$name.lammps.log" 2>&1)
  grep -q "^Loop time of .* for $steps steps" "$work/$name.lammps.log" ||
    { echo "LAMMPS did not run $steps steps" >&2; cat "$work/$name.lammps.log" >&2; exit 1; }
  # Its constants: e = 0.5 at 1 m/s particle-particle and against a flat wall (docs/physics.md §12.1).
  (cd "$work" && "$lmp" -nocite -in "$root/bench/lammps/restitution.in" -log none -echo none \
    -var vars "$name.vars" >"$name.restitution.log" 2>&1)
  awk '/^restitution at 1 m\/s/ { n++; if ($6 + 0 < 0.498 || $6 + 0 > 0.501 || $9 + 0 < 0.498 ||
      $9 + 0 > 0.501) bad = 1 } END { exit !(n == 1 && !bad) }' "$work/$name.restitution.log" ||
    { echo "LAMMPS restitution not 0.5 at 1 m/s" >&2; cat "$work/$name.restitution.log" >&2; exit 1; }
else
  echo "lmp not installed: the LAMMPS half skipped (deploy/install-deps.sh --bench)"
fi

# The paper's viscoelastic model has no LIGGGHTS counterpart: refused as a bad scene.
set +e
"$convert" "$root/examples/df3.5-helix25-short.scene" --steps "$steps" --random \
  --data "$work/x.data" --vars "$work/x.vars" --scene "$work/x.scene" 2>"$work/refused.txt"
rc=$?
set -e
[ "$rc" -eq 2 ] && grep -q "material.normal_damping" "$work/refused.txt" ||
  { echo "expected exit 2 naming material.normal_damping, got $rc" >&2; cat "$work/refused.txt" >&2; exit 1; }
echo "bench smoke test passed"
