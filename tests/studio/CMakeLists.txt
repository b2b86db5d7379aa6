# Tests of xmogen-studio: its option and script parsers on the controller alone (the app's
# library), and the executable end to end: headless scripts with the shipped model,
# option and script errors, autosave recovery, the GLFW window under Xvfb (skipped without
# xvfb-run).
file(GLOB XMOGEN_STUDIO_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(xmogen_studio_tests ${XMOGEN_STUDIO_TEST_SOURCES}
  $<TARGET_OBJECTS:xmogen_test_main>)
target_link_libraries(xmogen_studio_tests PRIVATE xmogen_studio_app Catch2::Catch2)
target_include_directories(xmogen_studio_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_compile_definitions(xmogen_studio_tests PRIVATE
  XMOGEN_SHARED_DIR="${XMOGEN_SHARED_DIR}"
  XMOGEN_XMOGEN_EXE="$<TARGET_FILE:xmogen>"
  XMOGEN_STUDIO_EXE="$<TARGET_FILE:xmogen-studio>"
  XMOGEN_TEST_TOOLS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../tools")
add_dependencies(xmogen_studio_tests xmogen-studio)
catch_discover_tests(xmogen_studio_tests
  PROPERTIES ENVIRONMENT "XMOGEN_RESOURCE_DIR=${XMOGEN_RESOURCE_DIR}" TIMEOUT 300)
