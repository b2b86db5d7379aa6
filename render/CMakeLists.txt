# render: OpenGL 3.3 core drawing (skeleton, floor, trail, camera) and the offscreen contexts
# (EGL device platform, OSMesa). GL functions are loaded at run time through the context
# (render/gl_api.h); only EGL and OSMesa themselves are linked.
add_library(xmogen_render STATIC
  gl_api.cpp offscreen_context.cpp render_target.cpp shader_program.cpp orbit_camera.cpp
  skeleton_scene.cpp skeleton_renderer.cpp clip_preview.cpp progressive_view.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/shader_sources.cpp)
target_include_directories(xmogen_render PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(xmogen_render PUBLIC xmogen_core glm::glm
  PRIVATE ${XMOGEN_EGL_LIBRARY} ${XMOGEN_OSMESA_LIBRARY})
target_include_directories(xmogen_render PRIVATE ${XMOGEN_EGL_INCLUDE_DIR} ${XMOGEN_OSMESA_INCLUDE_DIR})

# Shaders are embedded at configure time; editing one re-runs the configure step.
file(GLOB XMOGEN_SHADER_FILES CONFIGURE_DEPENDS
  ${XMOGEN_RESOURCE_DIR}/shaders/*.vert ${XMOGEN_RESOURCE_DIR}/shaders/*.frag)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${XMOGEN_SHADER_FILES})
set(SHADER_DIR ${XMOGEN_RESOURCE_DIR}/shaders)
set(OUT ${CMAKE_CURRENT_BINARY_DIR}/shader_sources.cpp)
include(${CMAKE_CURRENT_SOURCE_DIR}/embed_shaders.cmake)
