cmake_minimum_required(VERSION 3.20)
project(xmogen LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

option(XMOGEN_BUILD_STUDIO "Build the GL/GLFW/ImGui studio (when its libraries are installed)" ON)
option(XMOGEN_SANITIZE "Build with address and undefined-behaviour sanitizers" OFF)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

if(XMOGEN_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
add_compile_options(-Wall -Wextra -Wno-unused-parameter)

# Where the shipped resources live; the CLI falls back to this when run from the build tree.
set(XMOGEN_RESOURCE_DIR "${CMAKE_SOURCE_DIR}/resources")
# Real motion capture for tests, outside the product (tests skip with a message when absent).
set(XMOGEN_SHARED_DIR "${CMAKE_SOURCE_DIR}/../shared" CACHE PATH "Folder holding realdata/ and species/")

add_subdirectory(core)

# LibTorch (Debian's libtorch-dev, or a CUDA build through CMAKE_PREFIX_PATH) for models/.
find_package(Torch QUIET)
if(Torch_FOUND)
  # TORCH_CXX_FLAGS carries -D_GLIBCXX_USE_CXX11_ABI; split it into a list for targets.
  separate_arguments(XMOGEN_TORCH_CXX_FLAGS UNIX_COMMAND "${TORCH_CXX_FLAGS}")
  set(XMOGEN_HAVE_TORCH ON)
  add_subdirectory(models)
else()
  set(XMOGEN_HAVE_TORCH OFF)
  message(STATUS "LibTorch not found: building core and the data CLI only (install libtorch-dev)")
endif()

# render/ (offscreen OpenGL previews): built when EGL or OSMesa, the GL headers and glm are there
# (scripts/install-deps.sh installs them); without it `xmogen render` and the .gif previews fall
# back to the software stick figure.
find_path(XMOGEN_EGL_INCLUDE_DIR EGL/egl.h)
find_library(XMOGEN_EGL_LIBRARY EGL)
find_path(XMOGEN_OSMESA_INCLUDE_DIR GL/osmesa.h)
find_library(XMOGEN_OSMESA_LIBRARY OSMesa)
find_path(XMOGEN_GLCOREARB_INCLUDE_DIR GL/glcorearb.h)
find_package(glm QUIET)
if(XMOGEN_EGL_LIBRARY AND XMOGEN_EGL_INCLUDE_DIR AND XMOGEN_OSMESA_LIBRARY AND
   XMOGEN_OSMESA_INCLUDE_DIR AND XMOGEN_GLCOREARB_INCLUDE_DIR AND glm_FOUND)
  set(XMOGEN_HAVE_RENDER ON)
  add_subdirectory(render)
else()
  set(XMOGEN_HAVE_RENDER OFF)
  message(STATUS "EGL/OSMesa/glm not found: no GL renderer, software previews only "
                 "(scripts/install-deps.sh installs libegl-dev libosmesa6-dev libglm-dev)")
endif()

# The studio (ui/ + app/xmogen-studio): needs the renderer, LibTorch, Dear ImGui and GLFW.
set(XMOGEN_HAVE_STUDIO OFF)
if(XMOGEN_BUILD_STUDIO)
  find_package(PkgConfig)
  if(PkgConfig_FOUND)
    pkg_check_modules(IMGUI IMPORTED_TARGET imgui stb)
  endif()
  find_package(glfw3 3.3 QUIET)
  if(XMOGEN_HAVE_RENDER AND XMOGEN_HAVE_TORCH AND IMGUI_FOUND AND glfw3_FOUND)
    set(XMOGEN_HAVE_STUDIO ON)
    add_subdirectory(ui)
  else()
    message(STATUS "Studio not built: it needs render/ (EGL, OSMesa, glm), LibTorch, "
                   "libimgui-dev and libglfw3-dev (scripts/install-deps.sh installs them)")
  endif()
endif()

add_subdirectory(app)

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
