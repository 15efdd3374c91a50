# sc_bench: one Google Benchmark binary; every bench/bench_*.cc adds its benchmarks.
file(GLOB SC_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cc)
if(SC_BENCH_SOURCES)
  add_executable(sc_bench ${SC_BENCH_SOURCES})
  target_link_libraries(sc_bench PRIVATE sc_apps benchmark::benchmark benchmark::benchmark_main)
  target_include_directories(sc_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_compile_definitions(sc_bench PRIVATE SC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
