#!/bin/sh
# Fuzzes the two input readers with libFuzzer, AddressSanitizer and UndefinedBehaviorSanitizer,
# built with clang-14 in build-fuzz/: the scene reader and --set (tests/fuzz/fuzz_scene.cpp) and
# the checkpoint reader (tests/fuzz/fuzz_checkpoint.cpp). For each, every seed and regression
# input is run once, then the fuzzer mutates them for FUZZ_SECONDS (default 60) per target.
# Any crash, hang (an input taking over FUZZ_TIMEOUT s, default 10; raise it on a loaded
# machine, where a starved process can pass 10 s on a fast input), leak, sanitizer report or
# exception other than SceneError / CheckpointError fails the script; the input that did it is left in
# build-fuzz/artifacts/<target>/. FUZZ_TARGETS="fuzz_scene" (or fuzz_checkpoint) fuzzes one.
# Seeds of fuzz_scene: the repository's scenes/, tests/io/scenes, tests/fuzz/seeds, and the same
# scenes followed by --set strings (NUL-separated, see fuzz_scene.cpp). Seeds of
# fuzz_checkpoint: the checkpoints in tests/fuzz/checkpoints (three_balls.toml says how they
# were written).
set -e
cd "$(dirname "$0")/.."
seconds=${FUZZ_SECONDS:-60}
targets=${FUZZ_TARGETS:-"fuzz_scene fuzz_checkpoint"}
b=build-fuzz
CXX=clang++-14 cmake -S . -B $b -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCRUMBLE_FUZZ=ON \
  -DCRUMBLE_VTK=OFF -DCRUMBLE_TESTS=OFF > /dev/null
# shellcheck disable=SC2086  # the target list splits on spaces
cmake --build $b --target $targets

set_seed() {  # set_seed OUT SCENE SET...: the scene, then each --set after a NUL byte
  out=$seeds/$1 && cat "$2" > "$out" && shift 2
  for s in "$@"; do printf '\0%s' "$s" >> "$out"; done
}
seed_scenes() {
  for f in scenes/*.toml tests/io/scenes/*.toml tests/fuzz/seeds/*.toml; do
    [ -f "$f" ] && cp "$f" $seeds/
  done
  set_seed set_paper scenes/paper_triaxial.toml stage.shear.friction=0.6 'specimen.psd.by="mass"' \
    run.dt=2e-8 output.frames_every=5
  set_seed set_balls tests/fuzz/seeds/walls_bonds_import.toml wall.floor.normal='[0, 0, 1]' \
    material.glass.kn=8e6 stage.settle.steps=7
}

export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1
for t in $targets; do
  case $t in
    fuzz_scene) opts="-max_len=8192 -dict=tests/fuzz/scene.dict" regressions=tests/fuzz/regressions ;;
    fuzz_checkpoint) opts="-max_len=16384" regressions=tests/fuzz/checkpoint_regressions ;;
    *) echo "test-fuzz.sh: unknown target '$t' (fuzz_scene, fuzz_checkpoint)" >&2; exit 2 ;;
  esac
  seeds=$b/seeds/$t
  rm -rf $seeds && mkdir -p $seeds $b/corpus/$t $b/artifacts/$t
  if [ $t = fuzz_scene ]; then seed_scenes; else cp tests/fuzz/checkpoints/*.bin $seeds/; fi
  fuzz="$b/bin/$t -timeout=${FUZZ_TIMEOUT:-10} -rss_limit_mb=2048"
  # Every seed and every input of a bug found before ($regressions, if any), once each.
  inputs="$(find $seeds $regressions -type f 2>/dev/null | sort)"
  # shellcheck disable=SC2086  # option and input lists split on spaces
  $fuzz $opts $inputs 2>$b/replay-$t.log || { cat $b/replay-$t.log; exit 1; }
  echo "$t: $(echo "$inputs" | wc -l) inputs replayed"
  # Coverage-guided mutation for a bounded time; new inputs are kept in build-fuzz/corpus/<target>.
  # shellcheck disable=SC2086
  $fuzz $opts -max_total_time="$seconds" -print_final_stats=1 -artifact_prefix=$b/artifacts/$t/ \
    $b/corpus/$t $seeds 2>$b/fuzz-$t.log || { tail -60 $b/fuzz-$t.log; exit 1; }
  grep -E '^stat::(number_of_executed_units|average_exec_per_sec|new_units_added|peak_rss_mb)' $b/fuzz-$t.log
  echo "$t: no crash, hang or sanitizer report in ${seconds} s"
done
