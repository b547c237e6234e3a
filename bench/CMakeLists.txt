# relume_bench: speed against error, each figure beside a peer's run in the same run, written
# into docs/benchmarks.md (tables) and docs/images/bench_*.png (plots). Run: build/bench/relume_bench
add_executable(relume_bench relume_bench.cpp bench_report.cpp bench_convert.cpp bench_viewer.cpp
  bench_calibration.cpp bench_radiometry.cpp bench_augment.cpp)
target_link_libraries(relume_bench PRIVATE relume_render relume_reconstruct relume_policy
  ${OpenCV_LIBS} TBB::tbb nlohmann_json::nlohmann_json)
target_include_directories(relume_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(relume_bench SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_compile_definitions(relume_bench PRIVATE RELUME_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
