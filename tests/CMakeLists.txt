find_package(Catch2 2 REQUIRED)
include(Catch)

# One test binary per module folder; one CTest entry per Catch2 test case.
add_library(xmogen_test_main OBJECT test_main.cpp)
target_link_libraries(xmogen_test_main PUBLIC Catch2::Catch2)

file(GLOB XMOGEN_CORE_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/core/*.cpp)
add_executable(xmogen_core_tests ${XMOGEN_CORE_TEST_SOURCES} $<TARGET_OBJECTS:xmogen_test_main>)
target_link_libraries(xmogen_core_tests PRIVATE xmogen_core Catch2::Catch2)
target_include_directories(xmogen_core_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(xmogen_core_tests PRIVATE
  XMOGEN_SHARED_DIR="${XMOGEN_SHARED_DIR}"
  XMOGEN_XMOGEN_EXE="$<TARGET_FILE:xmogen>"
  XMOGEN_TEST_TOOLS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/tools")
catch_discover_tests(xmogen_core_tests
  PROPERTIES ENVIRONMENT "XMOGEN_RESOURCE_DIR=${XMOGEN_RESOURCE_DIR}")

# End-to-end tests of the xmogen executable (exit codes, help, written datasets).
file(GLOB XMOGEN_APP_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/app/*.cpp)
add_executable(xmogen_app_tests ${XMOGEN_APP_TEST_SOURCES} $<TARGET_OBJECTS:xmogen_test_main>)
target_link_libraries(xmogen_app_tests PRIVATE xmogen_core Catch2::Catch2)
target_include_directories(xmogen_app_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(xmogen_app_tests PRIVATE
  XMOGEN_SHARED_DIR="${XMOGEN_SHARED_DIR}"
  XMOGEN_XMOGEN_EXE="$<TARGET_FILE:xmogen>"
  XMOGEN_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  XMOGEN_TEST_TOOLS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/tools")
add_dependencies(xmogen_app_tests xmogen)
# tpose_command_test writes a CGAE bundle itself.
if(XMOGEN_HAVE_TORCH)
  target_link_libraries(xmogen_app_tests PRIVATE xmogen_models)
  target_compile_definitions(xmogen_app_tests PRIVATE XMOGEN_HAVE_TORCH=1)
endif()
if(XMOGEN_HAVE_RENDER)
  target_compile_definitions(xmogen_app_tests PRIVATE XMOGEN_HAVE_RENDER=1)
endif()
catch_discover_tests(xmogen_app_tests
  PROPERTIES ENVIRONMENT "XMOGEN_RESOURCE_DIR=${XMOGEN_RESOURCE_DIR}")

# Tests of the LibTorch models (one binary, with its own precompiled LibTorch header).
if(XMOGEN_HAVE_TORCH)
  file(GLOB XMOGEN_MODELS_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/models/*.cpp)
  add_executable(xmogen_models_tests ${XMOGEN_MODELS_TEST_SOURCES} $<TARGET_OBJECTS:xmogen_test_main>)
  target_link_libraries(xmogen_models_tests PRIVATE xmogen_models Catch2::Catch2)
  target_include_directories(xmogen_models_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(xmogen_models_tests PRIVATE
    XMOGEN_SHARED_DIR="${XMOGEN_SHARED_DIR}"
    XMOGEN_XMOGEN_EXE="$<TARGET_FILE:xmogen>")
  target_precompile_headers(xmogen_models_tests PRIVATE <torch/torch.h>)
  catch_discover_tests(xmogen_models_tests
    PROPERTIES ENVIRONMENT "XMOGEN_RESOURCE_DIR=${XMOGEN_RESOURCE_DIR}")
endif()

# Tests of the GL renderer, offscreen (EGL device or OSMesa: no display needed).
if(XMOGEN_HAVE_RENDER)
  file(GLOB XMOGEN_RENDER_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/render/*.cpp)
  add_executable(xmogen_render_tests ${XMOGEN_RENDER_TEST_SOURCES} $<TARGET_OBJECTS:xmogen_test_main>)
  target_link_libraries(xmogen_render_tests PRIVATE xmogen_render Catch2::Catch2)
  target_include_directories(xmogen_render_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(xmogen_render_tests PRIVATE
    XMOGEN_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/render/data")
  catch_discover_tests(xmogen_render_tests
    PROPERTIES ENVIRONMENT "XMOGEN_RESOURCE_DIR=${XMOGEN_RESOURCE_DIR}" TIMEOUT 300)
endif()

# Tests of the studio: the controller and the panels driven headless (EGL offscreen), with the
# shipped model. GL tests get a timeout (the slowest takes ~10 s): a crash inside the GL driver
# once left Catch's signal handler waiting on malloc's lock, a hang instead of a failure.
if(XMOGEN_HAVE_STUDIO)
  file(GLOB XMOGEN_UI_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/ui/*.cpp)
  add_executable(xmogen_ui_tests ${XMOGEN_UI_TEST_SOURCES} $<TARGET_OBJECTS:xmogen_test_main>)
  target_link_libraries(xmogen_ui_tests PRIVATE xmogen_ui Catch2::Catch2)
  target_include_directories(xmogen_ui_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(xmogen_ui_tests PRIVATE XMOGEN_SHARED_DIR="${XMOGEN_SHARED_DIR}"
    XMOGEN_XMOGEN_EXE="$<TARGET_FILE:xmogen>")
  catch_discover_tests(xmogen_ui_tests
    PROPERTIES ENVIRONMENT "XMOGEN_RESOURCE_DIR=${XMOGEN_RESOURCE_DIR}" TIMEOUT 300)
endif()

# Tests of xmogen-studio itself: options, scripts, the executable headless and under Xvfb.
if(XMOGEN_HAVE_STUDIO)
  add_subdirectory(studio)
endif()
