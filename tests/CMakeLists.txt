find_package(GTest REQUIRED)
include(GoogleTest)

# One test binary; tests mirror the library: tests/<role>/<concept>_test.cpp.
file(GLOB_RECURSE TSUBU_TEST_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp ${CMAKE_CURRENT_SOURCE_DIR}/support/*.cpp)
list(FILTER TSUBU_TEST_SOURCES EXCLUDE REGEX "/consumer/")
add_executable(tsubu_tests ${TSUBU_TEST_SOURCES})
target_include_directories(tsubu_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/lib)
target_link_libraries(tsubu_tests PRIVATE tsubu tsubu_warnings GTest::gtest GTest::gtest_main
  TBB::tbb embree)
if(TSUBU_WITH_TETGEN)
  target_link_libraries(tsubu_tests PRIVATE tsubu_tetgen)
  target_compile_definitions(tsubu_tests PRIVATE TSUBU_WITH_TETGEN=1)
endif()
target_compile_definitions(tsubu_tests PRIVATE
  TSUBU_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
  # Real data made by tools/fetch_test_data.sh (tools/dev.sh test runs it).
  TSUBU_EXTERNAL_DATA_DIR="${PROJECT_BINARY_DIR}/external_data"
  TSUBU_GOLDEN_DIR="${CMAKE_CURRENT_SOURCE_DIR}/golden"
  TSUBU_DOCS_DIR="${PROJECT_SOURCE_DIR}/docs"
  TSUBU_TEST_OUTPUT_DIR="${CMAKE_CURRENT_BINARY_DIR}/output")
gtest_discover_tests(tsubu_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)

# The tsubu command, driven as a user would.
if(TSUBU_BUILD_TOOLS)
  add_test(NAME cli.demo_renders COMMAND tsubu_cli render --demo --size 128x128 --passes 4 -q
    -o ${CMAKE_CURRENT_BINARY_DIR}/cli_demo.png)
  add_test(NAME cli.help COMMAND tsubu_cli render --help)
  # Every example scene in docs/examples renders.
  file(GLOB TSUBU_EXAMPLE_SCENES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/docs/examples/*.json)
  foreach(scene ${TSUBU_EXAMPLE_SCENES})
    get_filename_component(name ${scene} NAME_WE)
    add_test(NAME cli.example.${name} COMMAND tsubu_cli render ${scene} -q
      -o ${CMAKE_CURRENT_BINARY_DIR}/example_${name}.png)
  endforeach()
  add_test(NAME cli.bad_scene COMMAND tsubu_cli render ${CMAKE_CURRENT_SOURCE_DIR}/CMakeLists.txt -o x.png)
  set_tests_properties(cli.bad_scene PROPERTIES WILL_FAIL TRUE)
  add_test(NAME cli.bad_size COMMAND tsubu_cli render --demo --size 12xx -o x.png)
  set_tests_properties(cli.bad_size PROPERTIES WILL_FAIL TRUE)
  add_test(NAME cli.unknown_flag COMMAND tsubu_cli render --no-such-flag)
  set_tests_properties(cli.unknown_flag PROPERTIES WILL_FAIL TRUE)
  add_test(NAME cli.info_reads_vtk COMMAND tsubu_cli info ${CMAKE_CURRENT_SOURCE_DIR}/data/io/hybrid.vtk)
  set_tests_properties(cli.info_reads_vtk PROPERTIES PASS_REGULAR_EXPRESSION "UnstructuredVolumeObject")
  add_test(NAME cli.info_help COMMAND tsubu_cli info --help)
  add_test(NAME cli.info_bad_input COMMAND ${CMAKE_COMMAND} -DCMD=$<TARGET_FILE:tsubu_cli>
    "-DARGS=info;${CMAKE_CURRENT_SOURCE_DIR}/data/io/hybrid_o2.vtk"
    "-DEXPECT=hybrid_o2.vtk:2522: byte [0-9]+: cell 0 is a VTK_TRIQUADRATIC"
    -P ${CMAKE_CURRENT_SOURCE_DIR}/io/expect_cli_error.cmake)
endif()

if(TSUBU_WITH_VIEWER)
  add_test(NAME viewer.screenshot_matches_offscreen
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/viewer/run_viewer_test.sh $<TARGET_FILE:tsubu_cli>
      ${CMAKE_CURRENT_BINARY_DIR}/viewer)
  set_tests_properties(viewer.screenshot_matches_offscreen PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 180)
endif()

# Server code embeds tsubu through the installed package: install into a
# scratch prefix, then configure, build and run a small consumer against it.
add_test(NAME install.consumer
  COMMAND ${CMAKE_COMMAND}
    -DTSUBU_BUILD_DIR=${PROJECT_BINARY_DIR}
    -DCONSUMER_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer
    -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer_test.cmake)
set_tests_properties(install.consumer PROPERTIES TIMEOUT 600)
