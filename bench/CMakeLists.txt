find_package(benchmark REQUIRED)
# One Google Benchmark executable per kernel: bench/<kernel>_bench.cpp.
file(GLOB TSUBU_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
foreach(src ${TSUBU_BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(tsubu_${name} ${src})
  target_include_directories(tsubu_${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/lib)
  target_link_libraries(tsubu_${name} PRIVATE tsubu tsubu_warnings benchmark::benchmark TBB::tbb)
  # Real data for the benchmarks, fetched by bench/fetch_data.sh.
  target_compile_definitions(tsubu_${name} PRIVATE
    TSUBU_BENCH_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
endforeach()
