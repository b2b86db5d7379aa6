# models: LibTorch. The X-MoGen parts, trainers, sampler, bundles. Optional: without LibTorch the
# rest of the project (core, the data CLI) still builds and tests.
file(GLOB XMOGEN_MODELS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(xmogen_models STATIC ${XMOGEN_MODELS_SOURCES})
target_include_directories(xmogen_models PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(xmogen_models PUBLIC xmogen_core ${TORCH_LIBRARIES} ${CMAKE_DL_LIBS})
target_compile_options(xmogen_models PUBLIC ${XMOGEN_TORCH_CXX_FLAGS})
# LibTorch headers dominate compile time; one precompiled header serves every models file and
# the models tests (REUSE_FROM in tests/CMakeLists.txt).
target_precompile_headers(xmogen_models PRIVATE <torch/torch.h>)

# Data-parallel training (models/distributed.cpp): LibTorch's c10d Gloo headers include
# <gloo/...>, which Debian ships in libgloo-dev; libtorch_cpu already holds c10d itself.
find_path(XMOGEN_GLOO_INCLUDE_DIR gloo/config.h)
find_library(XMOGEN_GLOO_LIBRARY NAMES gloo)
if(XMOGEN_GLOO_INCLUDE_DIR AND XMOGEN_GLOO_LIBRARY)
  message(STATUS "c10d Gloo: data-parallel training enabled (${XMOGEN_GLOO_LIBRARY})")
  # USE_C10D_GLOO itself comes with Torch's compile definitions.
  target_compile_definitions(xmogen_models PUBLIC XMOGEN_HAVE_C10D)
  target_include_directories(xmogen_models PUBLIC ${XMOGEN_GLOO_INCLUDE_DIR})
  target_link_libraries(xmogen_models PUBLIC ${XMOGEN_GLOO_LIBRARY})
else()
  message(STATUS "c10d Gloo: gloo headers not found (install libgloo-dev): single-process only")
endif()
