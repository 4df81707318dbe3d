# The programs on top of the library, and the libraries they share (README "Layout"):
#   common/      dasray_app_common: `dasray render`'s options, decisions and run, volume sources,
#                --view, metric names; linked by the CLI, dasray-mpi and the Python module
#   bench/       dasray_bench_harness: `dasray bench`'s spec parser, runner and report
#   serve/       dasray_serve: the viewer's server and its embedded page (web/); optional
#   dasray/      the CLI: main and one cmd_*.cpp per subcommand
#   dasray-mpi/  `render` over MPI, when MPI is found
add_subdirectory(common)
add_subdirectory(bench)
if(DASRAY_BUILD_SERVE)
  add_subdirectory(serve)
endif()
add_subdirectory(dasray)
add_subdirectory(dasray-mpi)
