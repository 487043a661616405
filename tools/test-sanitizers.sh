#!/bin/sh
# The property, reader and analytic tests built with AddressSanitizer and
# UndefinedBehaviorSanitizer (build-asan/); any report fails them. About 5 minutes on 2 cores.
# Then the scene reader's fuzzer (tools/test-fuzz.sh, build-fuzz/, 60 s of fuzzing).
set -e
tests="test_contact_linear test_contact_law test_chung_ooi test_leapfrog test_bond_parallel test_fragments test_specimen test_analytic test_bond_cases test_scene_toml test_import test_determinism test_ledger_order test_divergence test_skips"
cmake -S . -B build-asan -G Ninja -DCRUMBLE_VTK=OFF -DCRUMBLE_SANITIZE=ON > /dev/null
cmake --build build-asan --target $tests
regex=$(echo $tests | sed 's/ /|/g')
# Determinism.EveryKernelSetGivesTheSameBits is three crushing runs (about 25 s optimised,
# 13 minutes instrumented): the optimised suite of the README runs it; its kernels are
# the ones the lane tests here run under the sanitizers.
GTEST_FILTER=-Determinism.EveryKernelSetGivesTheSameBits ctest --test-dir build-asan --output-on-failure -j2 -R "^($regex)\$"
tools/test-fuzz.sh
