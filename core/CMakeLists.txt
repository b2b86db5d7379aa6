# core: no LibTorch, no GL. Skeleton, species, features, datasets, the procedural zoo.
file(GLOB XMOGEN_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(xmogen_core STATIC ${XMOGEN_CORE_SOURCES})
target_include_directories(xmogen_core PUBLIC ${CMAKE_SOURCE_DIR})

find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)
# Debian ships tinygltf as a shared library (README.Debian): link it, no TINYGLTF_IMPLEMENTATION.
find_package(TinyGLTF REQUIRED)
find_path(WORDNET_INCLUDE_DIR wn.h REQUIRED)
find_library(WORDNET_LIBRARY NAMES WN wordnet REQUIRED)
target_include_directories(xmogen_core PRIVATE ${WORDNET_INCLUDE_DIR})
target_link_libraries(xmogen_core PUBLIC nlohmann_json::nlohmann_json Threads::Threads TinyGLTF::TinyGLTF PRIVATE ${WORDNET_LIBRARY})
target_compile_definitions(xmogen_core PUBLIC
  XMOGEN_RESOURCE_DIR="${XMOGEN_RESOURCE_DIR}")
