# Fuzz targets, one per reader (docs/architecture.md, "Fuzzing"), in fuzz_targets.cpp, linked
# into two binaries:
#   relume_fuzz_replay  in every build: ctest runs each target's seed corpus (corpus/<name>/) and
#                       every input that ever crashed it (regressions/<name>/) once;
#   relume_fuzz         with RELUME_FUZZ (clang, sanitizer build): the libFuzzer binary that
#                       scripts/fuzz.sh runs for a bounded time, the target named by
#                       RELUME_FUZZ_TARGET.

add_library(relume_fuzz_targets STATIC ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_targets.cpp)
target_link_libraries(relume_fuzz_targets PUBLIC relume_reconstruct relume_policy)
target_include_directories(relume_fuzz_targets PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

add_executable(relume_fuzz_replay ${CMAKE_CURRENT_SOURCE_DIR}/replay_main.cpp)
target_link_libraries(relume_fuzz_replay PRIVATE relume_fuzz_targets relume_policy)

if(RELUME_FUZZ)
  target_compile_options(relume_fuzz_targets PRIVATE -fsanitize=fuzzer-no-link)
  add_executable(relume_fuzz ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_main.cpp)
  target_link_libraries(relume_fuzz PRIVATE relume_fuzz_targets relume_policy)
  target_link_options(relume_fuzz PRIVATE -fsanitize=fuzzer)
endif()

# One replay test per seed corpus: the folders under corpus/ are the targets (a folder without
# a target fails its replay, and a target without a folder fails scripts/fuzz.sh).
file(GLOB relume_fuzz_corpora LIST_DIRECTORIES true CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/corpus/*)
foreach(corpus ${relume_fuzz_corpora})
  get_filename_component(name ${corpus} NAME)
  set(inputs ${corpus})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
    list(APPEND inputs ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
  endif()
  add_test(NAME fuzz_replay.${name} COMMAND relume_fuzz_replay ${name} ${inputs})
  set_tests_properties(fuzz_replay.${name} PROPERTIES LABELS fuzz)
endforeach()

# Writes the seed corpora (corpus/<name>/) with Relume's own writers: not built by default; run
# by hand when a reader learns a new variant:
#   ninja -C build relume_fuzz_seeds &&
#   build/tests/fuzz/relume_fuzz_seeds tests/fuzz/corpus samples/projects/hotel-room.relume.json
add_executable(relume_fuzz_seeds EXCLUDE_FROM_ALL ${CMAKE_CURRENT_SOURCE_DIR}/make_seeds.cpp)
target_link_libraries(relume_fuzz_seeds PRIVATE relume_test_support relume_reconstruct relume_policy
                      ${OpenCV_LIBS} OpenEXR::OpenEXR)
target_include_directories(relume_fuzz_seeds SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
