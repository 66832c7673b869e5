#!/usr/bin/env bash
# pipeflow against LIGGGHTS 3.8, side by side, single thread, same model, same state, same steps.
#
#   bench/compare_liggghts.sh [--steps N] [--repeat R] [--case smooth|helix|df2.5-helix|all] [--random] [--fresh]
#                             [--liggghts-only] [--flux SECONDS] [--lammps [--tangential-damping X]]
#
# For each case (bench/scenes/pipe_df3.5.scene: Df = 3.5, Vf = 0.15, N = 2297, L = 1 m, smooth wall;
# bench/scenes/pipe_df3.5_helix.scene: the same with a helix of wavelength 25 mm, 1760 beads;
# bench/scenes/pipe_df2.5_helix.scene, df2.5-helix: Df = 2.5, Vf = 0.175, N = 1352, L = 0.989 m, a helix
# of wavelength 23 mm):
#   1. pipeflow runs the scene to a steady state and saves it (--save-scene), cached under
#      $BUILD_DIR/bench-state/ and reused while the scene file is unchanged (--fresh recomputes);
#   2. pipeflow_state_to_liggghts turns that state into a LIGGGHTS data file and a pipeflow scene of
#      exactly N steps from the same bodies;
#   3. both codes run it, R times each, alternating; the best run of each counts. pipeflow's figure is
#      the summary's particle_steps_per_second, LIGGGHTS' is grains x steps / its "Loop time"; the
#      ratio is also given from each process's CPU time, which other load on the machine disturbs less,
#      and from each process's whole wall time (start-up and output included, as a user waits for it).
# --random starts from the scene's random initial state (pipeflow's placement, v_z = 0) instead of a
# steady state;
# --liggghts-only skips pipeflow (with --random it needs no pipeflow-worker at all).
# --flux SECONDS: a physics check instead of a race: both codes run once, SECONDS of simulated time
# (instead of --steps) from the same state, sampling the mean v_z of the grains every 1 ms (pipeflow:
# its run file's observables/mean_axial_velocity; LIGGGHTS: fix ave/time), and each code's time
# average <v_z> (downward positive, over the samples at 1, 2, ... ms) and Q = N m <v_z> / L are printed with
# a standard error from 10 block averages, and the ratio pipeflow / LIGGGHTS. Files: $BUILD_DIR/bench-run/
# CASE-flux.*; 1 s is 1.67e6 steps, about 1.3 + 3 min for the smooth case.
# --lammps: LAMMPS (`lmp`, Debian's 29 Sep 2021) instead of LIGGGHTS, on the paper's model (pipeflow's
# defaults: viscoelastic damping, friction_cap TOTAL; LAMMPS pair_style granular, bench/lammps/pipe.in),
# smooth wall only: bench/scenes/pipe_df3.5_paper.scene (--case smooth) and the same at L = 0.1 m,
# N = 230 (pipe_df3.5_paper_short.scene, --case short; --case all: both) to its steady state, then as
# above (files lammps-CASE*). --tangential-damping X: LAMMPS' tangential damping multiplier (default 1, the paper's
# gamma_t = gamma_n; 0 = none; files lammps-CASE-tdampX*); pipeflow has no such switch, so X != 1
# needs --liggghts-only, which with --lammps skips pipeflow likewise.
#
# BUILD_DIR (default ./build) is the CMake build directory; it is configured and the two targets
# built when needed. Needs LIGGGHTS (with --lammps, LAMMPS): deploy/install-deps.sh --bench.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="$(realpath -m "${BUILD_DIR:-$root/build}")"
steps=20000
repeat=3
cases=(smooth helix)
random=0
fresh=0
pipeflow=1
flux=
blocks=10
lammps=0
tdamp=1
case_given=

usage() { sed -n '2,37p' "$0" | sed 's/^# \{0,1\}//'; }
while [ $# -gt 0 ]; do
  case "$1" in
    --steps) steps="$2"; shift 2 ;;
    --repeat) repeat="$2"; shift 2 ;;
    --case)
      case_given="$2"
      case "$2" in
        smooth|helix|df2.5-helix|short) cases=("$2") ;;
        all) cases=(smooth helix df2.5-helix) ;;
        *) echo "compare_liggghts.sh: --case must be smooth, helix, df2.5-helix, short (--lammps) or all" >&2
          exit 2 ;;
      esac
      shift 2 ;;
    --random) random=1; shift ;;
    --fresh) fresh=1; shift ;;
    --liggghts-only) pipeflow=0; shift ;;
    --flux) flux="$2"; shift 2 ;;
    --lammps) lammps=1; shift ;;
    --tangential-damping) tdamp="$2"; shift 2 ;;
    -h|--help) usage; exit 0 ;;
    *) echo "compare_liggghts.sh: unknown argument '$1'" >&2; usage >&2; exit 2 ;;
  esac
done
[[ "$steps" =~ ^[1-9][0-9]*$ ]] || { echo "compare_liggghts.sh: --steps must be a positive integer" >&2; exit 2; }
[[ "$repeat" =~ ^[1-9][0-9]*$ ]] || { echo "compare_liggghts.sh: --repeat must be a positive integer" >&2; exit 2; }
if [ -n "$flux" ]; then
  awk -v t="$flux" 'BEGIN { exit !(t ~ /^[0-9]*\.?[0-9]+([eE][-+]?[0-9]+)?$/ && t > 0) }' ||
    { echo "compare_liggghts.sh: --flux must be a positive number of seconds" >&2; exit 2; }
  repeat=1
fi

awk -v x="$tdamp" 'BEGIN { exit !(x ~ /^[0-9]*\.?[0-9]+([eE][-+]?[0-9]+)?$/) }' ||
  { echo "compare_liggghts.sh: --tangential-damping must be a number >= 0" >&2; exit 2; }
# The reference code: LIGGGHTS on its own model, or LAMMPS on the paper's.
if [ "$lammps" -eq 1 ]; then
  ref=LAMMPS
  ref_bin="$(command -v lmp || command -v lmp_serial || true)"
  ref_in="$root/bench/lammps/pipe.in"
  ref_args=(-nocite -var tdamp "$tdamp")
  convert_args=(--lammps)
  prefix=lammps-  # of the files of a run and of the steady state
  case "$case_given" in
    ''|smooth) cases=(smooth) ;;
    short) cases=(short) ;;
    all) cases=(smooth short) ;;
    *) echo "compare_liggghts.sh: --lammps runs the smooth wall only: --case smooth, short or all" >&2; exit 2 ;;
  esac
  if [ "$pipeflow" -eq 1 ] && awk -v x="$tdamp" 'BEGIN { exit !(x != 1) }'; then
    echo "compare_liggghts.sh: pipeflow cannot switch tangential damping; use --liggghts-only with" \
      "--tangential-damping $tdamp" >&2
    exit 2
  fi
else
  ref=LIGGGHTS
  ref_bin="$(command -v liggghts || true)"
  ref_in="$root/bench/liggghts/pipe.in"
  ref_args=()
  convert_args=()
  prefix=
  [ "$tdamp" = 1 ] || { echo "compare_liggghts.sh: --tangential-damping needs --lammps" >&2; exit 2; }
fi
if [ -z "$ref_bin" ]; then
  echo "compare_liggghts.sh: $ref not found; install it with deploy/install-deps.sh --bench" >&2
  exit 1
fi

# Build what this needs (only these targets, so the rest of the tree may be mid-edit).
targets=(pipeflow_state_to_liggghts)
need_worker=$(( pipeflow == 1 || random == 0 ))
[ "$need_worker" -eq 1 ] && targets+=(pipeflow-worker)
if [ ! -f "$build/CMakeCache.txt" ]; then
  cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release >/dev/null
fi
cmake --build "$build" -j"$(nproc)" --target "${targets[@]}" >/dev/null
convert="$build/bench/pipeflow_state_to_liggghts"
worker="$build/bin/pipeflow-worker"

# Both codes single-threaded.
export OMP_NUM_THREADS=1

work="$build/bench-run"
cache="$build/bench-state"
mkdir -p "$work" "$cache"

# CPU and wall time of the commands below, as "user sys real" seconds (bash's `time`).
TIMEFORMAT='%3U %3S %3R'
min_cpu() {  # min_cpu BEST FILE: the smaller of BEST (0 = none yet) and the user + sys time in FILE
  awk -v best="$1" '{ t = $1 + $2 } END { print (best == 0 || t < best ? t : best) }' "$2"
}
min_wall() {  # min_wall BEST FILE: the smaller of BEST (0 = none yet) and the wall time in FILE
  awk -v best="$1" '{ t = $3 } END { print (best == 0 || t < best ? t : best) }' "$2"
}

json_number() {  # json_number FIELD FILE: the number after "FIELD": in a JSON summary, quoted or not
  # (protobuf's JSON mapping quotes 64-bit integers: "steps": "20000")
  sed -n "s/.*\"$1\"[[:space:]]*:[[:space:]]*\"\{0,1\}\([-+0-9.eE]*\).*/\1/p" "$2" | head -n 1
}

h5_series() {  # h5_series RUN.h5 GROUP: "step value" lines of the time series GROUP of a run file
  local f
  for f in step value; do
    h5dump -m '%.10g' -y -w 0 -o "$work/h5_series.$f" -d "$2/$f" "$1" >/dev/null
    tr -s ', ' '\n\n' <"$work/h5_series.$f" | grep -v '^$' >"$work/h5_series.$f.col"
  done
  paste -d' ' "$work/h5_series.step.col" "$work/h5_series.value.col"
  rm -f "$work"/h5_series.*
}

block_stats() {  # block_stats SIGN EVERY FILE: "mean s.e. samples" of SIGN x the value of the "step value"
  # lines of FILE at steps k EVERY, k > 0 (# lines skipped); s.e. from $blocks consecutive equal blocks.
  awk -v sign="$1" -v every="$2" -v nb="$blocks" '!/^#/ && NF >= 2 && $1 > 0 && $1 % every == 0 {
      v[n++] = sign * $2 }
    END {
      if (n < nb) { print "- - " n; exit }
      for (i = 0; i < n; i++) { s += v[i]; b[int(i * nb / n)] += v[i]; c[int(i * nb / n)]++ }
      m = s / n
      for (k = 0; k < nb; k++) { d = b[k] / c[k] - m; ss += d * d }
      printf "%.6g %.3g %d\n", m, sqrt(ss / (nb * (nb - 1))), n
    }' "$3"
}

steady_state() {  # steady_state CASE SCENE: prints the path of the cached steady state
  local name="$1" scene="$2"
  local key
  key="$(sha256sum "$scene" | cut -c1-16)"
  local state="$cache/$name-$key.scene"
  if [ "$fresh" -eq 1 ] || [ ! -s "$state" ]; then
    echo "  [$name] running $scene to its steady state (cached as $state) ..." >&2
    local t0=$SECONDS
    if ! "$worker" run "$scene" --threads 1 --save-scene "$state.tmp" --out "$cache/$name.h5" --json \
        >"$cache/$name.summary.json" \
        2>"$cache/$name.log"; then
      echo "compare_liggghts.sh: the steady-state run failed; see $cache/$name.log" >&2
      tail -n 5 "$cache/$name.log" >&2
      exit 1
    fi
    mv "$state.tmp" "$state"
    echo "  [$name] steady state after $((SECONDS - t0)) s: mean axial velocity" \
      "$(json_number mean_axial_velocity "$cache/$name.summary.json") m/s" >&2
  fi
  echo "$state"
}

ref_title="LIGGGHTS 3.8"
[ "$lammps" -eq 1 ] && ref_title="LAMMPS ($("$ref_bin" -h | sed -n 's/^Large-scale Atomic.Molecular Massively Parallel Simulator - //p' | head -n 1), paper's model, tangential damping x $tdamp)"
if [ -n "$flux" ]; then
  echo "pipeflow vs $ref_title: mass flux over $flux s from the same state, one thread each" \
    "($(nproc --all) cores, load $(cut -d' ' -f1-3 /proc/loadavg))"
else
  echo "pipeflow vs $ref_title: $steps steps, best of $repeat, one thread each" \
    "($(nproc --all) cores, load $(cut -d' ' -f1-3 /proc/loadavg))"
fi
flux_rows=()
row='%-11s %7s %6s %16s %16s %6s %6s %6s %9s %9s %8s %8s\n'
printf "$row" case grains beads "pipeflow p-st/s" "$ref p-st/s" ratio cpu wall "pf <v_z>" "ref <v_z>" \
  "pf lists" "ref lists"

for name in "${cases[@]}"; do
  case "$name" in
    smooth) scene="$root/bench/scenes/pipe_df3.5.scene"
      [ "$lammps" -eq 1 ] && scene="$root/bench/scenes/pipe_df3.5_paper.scene" ;;
    helix) scene="$root/bench/scenes/pipe_df3.5_helix.scene" ;;
    df2.5-helix) scene="$root/bench/scenes/pipe_df2.5_helix.scene" ;;
    short) scene="$root/bench/scenes/pipe_df3.5_paper_short.scene" ;;
  esac
  run="$prefix$name"  # the files of this run: $work/$run.*
  [ "$tdamp" = 1 ] || run="$run-tdamp$tdamp"
  [ -n "$flux" ] && run="$run-flux"
  if [ "$random" -eq 1 ]; then
    from=("$scene" --random)
  else
    from=("$(steady_state "$prefix$name" "$scene")")
  fi
  convert_run() {  # the data, vars and scene of a run of $steps steps
    "$convert" "${from[@]}" --steps "$steps" --data "$work/$run.data" --vars "$work/$run.vars" \
      --scene "$work/$run.scene" "${convert_args[@]}" >/dev/null
  }
  lg_extra=()
  if [ -n "$flux" ]; then  # the step count of $flux seconds, and a sample every 1 ms
    steps=1 && convert_run
    dt="$(awk '$2 == "timestep" { print $4 }' "$work/$run.vars")"
    steps="$(awk -v t="$flux" -v dt="$dt" 'BEGIN { printf "%d", t / dt + 0.5 }')"
    every="$(awk -v dt="$dt" 'BEGIN { printf "%d", 1e-3 / dt + 0.5 }')"
    lg_extra=(-var every "$every" -var series "$run.liggghts.series")
    echo "  [$name] $steps steps of $(printf '%g' "$dt") s each, both codes ($ref samples every $every steps) ..." >&2
  fi
  convert_run
  grains="$(awk '$2 == "grains" { print $4 }' "$work/$run.vars")"
  beads="$(awk '$2 == "beads" { print $4 }' "$work/$run.vars")"

  best_pf=0 best_lg=0 cpu_pf=0 cpu_lg=0 wall_pf=0 wall_lg=0 vz_pf=- vz_lg=- lists_pf=- lists_lg=-
  for ((r = 1; r <= repeat; r++)); do
    if [ "$pipeflow" -eq 1 ]; then
      if ! { time "$worker" run "$work/$run.scene" --threads 1 --out "$work/$run.h5" --json \
          >"$work/$run.pipeflow.json" 2>"$work/$run.pipeflow.log"; } 2>"$work/$run.pipeflow.cpu"; then
        echo "compare_liggghts.sh: pipeflow failed; see $work/$run.pipeflow.log" >&2
        tail -n 5 "$work/$run.pipeflow.log" >&2
        exit 1
      fi
      pf_steps="$(json_number steps "$work/$run.pipeflow.json")"
      if [ "$pf_steps" != "$steps" ]; then
        echo "compare_liggghts.sh: pipeflow ran $pf_steps steps, not $steps" >&2
        exit 1
      fi
      pss="$(json_number particle_steps_per_second "$work/$run.pipeflow.json")"
      best_pf="$(awk -v a="$best_pf" -v b="$pss" 'BEGIN { print (b > a ? b : a) }')"
      vz_pf="$(printf '%.4g' "$(json_number mean_axial_velocity "$work/$run.pipeflow.json")")"
      lists_pf="$(json_number neighbor_rebuilds "$work/$run.pipeflow.json")"
      cpu_pf="$(min_cpu "$cpu_pf" "$work/$run.pipeflow.cpu")"
      wall_pf="$(min_wall "$wall_pf" "$work/$run.pipeflow.cpu")"
    fi

    { time (cd "$work" && "$ref_bin" -in "$ref_in" -log none -echo none "${ref_args[@]}" \
      -var data "$run.data" -var vars "$run.vars" -var steps "$steps" "${lg_extra[@]}" \
      >"$run.liggghts.log" 2>&1)
    } 2>"$work/$run.liggghts.cpu" || {
      echo "compare_liggghts.sh: $ref failed; see $work/$run.liggghts.log" >&2
      grep -m 3 -E 'ERROR|Lost' "$work/$run.liggghts.log" >&2 || tail -n 5 "$work/$run.liggghts.log" >&2
      exit 1
    }
    # "Loop time of T on 1 procs for S steps with A atoms"
    read -r loop lg_steps < <(awk '/^Loop time of/ { print $4, $9 }' "$work/$run.liggghts.log")
    if [ "$lg_steps" != "$steps" ]; then
      echo "compare_liggghts.sh: $ref ran $lg_steps steps, not $steps" >&2
      exit 1
    fi
    pss="$(awk -v n="$grains" -v s="$steps" -v t="$loop" 'BEGIN { printf "%.6g", n * s / t }')"
    best_lg="$(awk -v a="$best_lg" -v b="$pss" 'BEGIN { print (b > a ? b : a) }')"
    # Downward positive, as pipeflow reports it: minus the last thermo line's mean v_z.
    vz_lg="$(awk -v s="$steps" '$1 == s && NF == 4 { v = -$4 } END { printf "%.4g", v }' \
      "$work/$run.liggghts.log")"
    lists_lg="$(awk '/^Neighbor list builds/ { print $5 }' "$work/$run.liggghts.log")"
    cpu_lg="$(min_cpu "$cpu_lg" "$work/$run.liggghts.cpu")"
    wall_lg="$(min_wall "$wall_lg" "$work/$run.liggghts.cpu")"
  done

  if [ "$pipeflow" -eq 1 ]; then
    ratio="$(awk -v a="$best_pf" -v b="$best_lg" 'BEGIN { printf "%.2f", a / b }')"
    cpu_ratio="$(awk -v a="$cpu_pf" -v b="$cpu_lg" 'BEGIN { printf "%.2f", b / a }')"
    wall_ratio="$(awk -v a="$wall_pf" -v b="$wall_lg" 'BEGIN { printf "%.2f", b / a }')"
    pf_text="$(printf '%.4g' "$best_pf")"
  else
    ratio=- cpu_ratio=- wall_ratio=- pf_text=-
  fi
  printf "$row" "$name" "$grains" "$beads" "$pf_text" "$(printf '%.4g' "$best_lg")" "$ratio" "$cpu_ratio" "$wall_ratio" \
    "$vz_pf" "$vz_lg" "$lists_pf" "$lists_lg"

  if [ -n "$flux" ]; then
    # N m / L, from the same state for both codes.
    nm_l="$(awk '$2 == "grains" { n = $4 } $2 == "grain_mass" { m = $4 } $2 == "length" { l = $4 }
      END { printf "%.10g", n * m / l }' "$work/$run.vars")"
    read -r m_lg se_lg n_lg < <(block_stats -1 "$every" "$work/$run.liggghts.series")
    m_pf=- se_pf=- n_pf=-
    if [ "$pipeflow" -eq 1 ]; then
      h5_series "$work/$run.h5" /observables/mean_axial_velocity >"$work/$run.pipeflow.series"
      read -r m_pf se_pf n_pf < <(block_stats 1 "$every" "$work/$run.pipeflow.series")
    fi
    flux_rows+=("$(awk -v c="$name" -v t="$flux" -v s="$steps" -v nml="$nm_l" \
      -v mp="$m_pf" -v sp="$se_pf" -v np="$n_pf" -v ml="$m_lg" -v sl="$se_lg" -v nl="$n_lg" 'BEGIN {
        pf = (mp == "-") ? "-" : sprintf("%.4f +- %.4f", mp, sp)
        lg = (ml == "-") ? "-" : sprintf("%.4f +- %.4f", ml, sl)
        qp = (mp == "-") ? "-" : sprintf("%.3e +- %.1e", nml * mp, nml * sp)
        ql = (ml == "-") ? "-" : sprintf("%.3e +- %.1e", nml * ml, nml * sl)
        r = "-"; z = "-"
        if (mp != "-" && ml != "-") {
          r = sprintf("%.4f +- %.4f", mp / ml, mp / ml * sqrt((sp / mp) ^ 2 + (sl / ml) ^ 2))
          z = sprintf("%+.1f", (mp - ml) / sqrt(sp ^ 2 + sl ^ 2))
        }
        printf "%-7s %5s %8d %9s | %-17s %-19s | %-17s %-19s | %-17s %6s", c, t, s, np "/" nl, pf, qp, lg, ql, r, z
      }')")
  fi
done
echo "p-st/s: particle-steps per second (grains x steps / the code's own wall time of its time loop);"
echo "ratio: pipeflow / $ref of those; cpu: the same ratio from each process's CPU time (user + sys,"
echo "start-up included), less disturbed by other load on the machine; wall: the same ratio from each"
echo "process's whole wall time (start-up and output included), as a user waits for it."
echo "<v_z>: mean downward velocity, m/s (pipeflow: over the run; $ref: at its end)."
echo "lists: neighbour list builds during the timed run (of the last repeat)."
if [ -n "$flux" ]; then
  echo
  echo "Mass flux over the whole run, from the same state (<v_z>: time average of the mean downward"
  echo "velocity of the grains, sampled at 1, 2, ... ms; +- one standard error from $blocks blocks):"
  printf '%-7s %5s %8s %9s | %-17s %-19s | %-17s %-19s | %-17s %6s\n' case s steps samples \
    "pipeflow <v_z>" "pipeflow Q [kg/s]" "$ref <v_z>" "$ref Q [kg/s]" "ratio pf / ref" "diff/σ"
  printf '%s\n' "${flux_rows[@]}"
  echo "samples: pipeflow / $ref; diff/σ: (pipeflow - $ref) / the combined standard error."
fi
