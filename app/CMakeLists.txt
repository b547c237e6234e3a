# app/: the window program and the command-line subcommands. The command-line part (relume_cli)
# links no ImGui; the `relume` executable adds the window.
add_library(relume_cli STATIC cli.cpp cli_args.cpp cli_estimate.cpp cli_options.cpp cli_output.cpp
  cli_probe.cpp cli_render.cpp cli_solve.cpp)
target_link_libraries(relume_cli
  PUBLIC relume_render relume_reconstruct relume_policy
  PRIVATE nlohmann_json::nlohmann_json)
add_executable(relume main.cpp)
target_link_libraries(relume PRIVATE relume_cli relume_ui relume_policy)
