find_package(CLI11 REQUIRED)
file(GLOB TSUBU_TOOL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tsubu/*.cpp)
add_executable(tsubu_cli ${TSUBU_TOOL_SOURCES})
set_target_properties(tsubu_cli PROPERTIES OUTPUT_NAME tsubu
  INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
target_link_libraries(tsubu_cli PRIVATE tsubu tsubu_warnings CLI11::CLI11)
target_include_directories(tsubu_cli PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(tsubu_cli PRIVATE TSUBU_VERSION_STRING="${PROJECT_VERSION}")
install(TARGETS tsubu_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
