find_package(benchmark REQUIRED)
# One Google Benchmark executable per kernel: bench/<kernel>_bench.cpp.
file(GLOB TSUBU_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
# A benchmark file that defines its own main() says so with "int main(" in it;
# the rest share support/bench_main.cpp.
foreach(src ${TSUBU_BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  file(STRINGS ${src} own_main REGEX "^int main\\(")
  if(own_main)
    add_executable(tsubu_${name} ${src})
  else()
    add_executable(tsubu_${name} ${src} ${CMAKE_CURRENT_SOURCE_DIR}/support/bench_main.cpp)
  endif()
  target_include_directories(tsubu_${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/lib)
  target_link_libraries(tsubu_${name} PRIVATE tsubu tsubu_warnings benchmark::benchmark TBB::tbb)
  # Real data for the benchmarks, fetched by bench/fetch_data.sh.
  target_compile_definitions(tsubu_${name} PRIVATE
    TSUBU_BENCH_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
endforeach()
# The import benchmark writes zlib-compressed VTK XML files itself.
target_link_libraries(tsubu_import_bench PRIVATE ZLIB::ZLIB)
