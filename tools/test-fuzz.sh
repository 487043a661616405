#!/bin/sh
# Fuzzes the scene reader and --set (tests/fuzz/fuzz_scene.cpp) with libFuzzer, AddressSanitizer
# and UndefinedBehaviorSanitizer, built with clang-14 in build-fuzz/. First every seed and
# regression input is run once, then the fuzzer mutates them for FUZZ_SECONDS (default 60).
# Any crash, hang (an input taking over 10 s), leak, sanitizer report or exception other than
# SceneError fails the script; the input that did it is left in build-fuzz/artifacts/.
# Seeds: the repository's scenes/, ../shared/scenes when present, tests/io/scenes, tests/fuzz/seeds,
# and the same scenes followed by --set strings (NUL-separated, see fuzz_scene.cpp).
set -e
cd "$(dirname "$0")/.."
seconds=${FUZZ_SECONDS:-60}
b=build-fuzz
CXX=clang++-14 cmake -S . -B $b -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCRUMBLE_FUZZ=ON \
  -DCRUMBLE_VTK=OFF -DCRUMBLE_TESTS=OFF > /dev/null
cmake --build $b --target fuzz_scene

seeds=$b/seeds
rm -rf $seeds && mkdir -p $seeds $b/corpus $b/artifacts
for f in scenes/*.toml ../shared/scenes/*.toml tests/io/scenes/*.toml tests/fuzz/seeds/*.toml; do
  [ -f "$f" ] && cp "$f" $seeds/
done
set_seed() {  # set_seed OUT SCENE SET...: the scene, then each --set after a NUL byte
  out=$seeds/$1 && cat "$2" > "$out" && shift 2
  for s in "$@"; do printf '\0%s' "$s" >> "$out"; done
}
set_seed set_paper scenes/paper_triaxial.toml stage.shear.friction=0.6 'specimen.psd.by="mass"' \
  run.dt=2e-8 output.frames_every=5
set_seed set_balls tests/fuzz/seeds/walls_bonds_import.toml wall.floor.normal='[0, 0, 1]' \
  material.glass.kn=8e6 stage.settle.steps=7

export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1
fuzz="$b/bin/fuzz_scene -timeout=10 -rss_limit_mb=2048 -max_len=8192"
# Every seed and every input of a bug found before (tests/fuzz/regressions), once each.
inputs="$(find $seeds tests/fuzz/regressions -type f | sort)"
$fuzz $inputs 2>$b/replay.log || { cat $b/replay.log; exit 1; }
echo "fuzz_scene: $(echo "$inputs" | wc -l) inputs replayed"
# Coverage-guided mutation for a bounded time; new inputs are kept in build-fuzz/corpus.
$fuzz -max_total_time=$seconds -print_final_stats=1 -dict=tests/fuzz/scene.dict \
  -artifact_prefix=$b/artifacts/ $b/corpus $seeds 2>$b/fuzz.log || { tail -60 $b/fuzz.log; exit 1; }
grep -E '^stat::(number_of_executed_units|average_exec_per_sec|new_units_added|peak_rss_mb)' $b/fuzz.log
echo "fuzz_scene: no crash, hang or sanitizer report in ${seconds} s"
