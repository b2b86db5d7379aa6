# The command-line tool links core only (models joins it in a later issue); thin main().
file(GLOB XMOGEN_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
add_executable(xmogen xmogen_main.cpp ${XMOGEN_CLI_SOURCES})
target_include_directories(xmogen PRIVATE ${CMAKE_SOURCE_DIR})
target_link_libraries(xmogen PRIVATE xmogen_core)
# The training verbs call models/ through a LibTorch-free header (models/stage_training.h).
if(XMOGEN_HAVE_TORCH)
  target_link_libraries(xmogen PRIVATE xmogen_models)
  target_compile_definitions(xmogen PRIVATE XMOGEN_HAVE_TORCH=1)
endif()
# `xmogen render` and the .gif previews draw with the GL renderer when it is built.
if(XMOGEN_HAVE_RENDER)
  target_link_libraries(xmogen PRIVATE xmogen_render)
  target_compile_definitions(xmogen PRIVATE XMOGEN_HAVE_RENDER=1)
endif()

# xmogen-studio: the authoring app (GLFW window, or --headless through ui/headless_host.h). Its
# parts (options, hosts, script, bench) are a library the studio tests link too; the
# executable is the thin main.
file(GLOB XMOGEN_STUDIO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/studio/*.cpp)
list(REMOVE_ITEM XMOGEN_STUDIO_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/studio/studio_main.cpp)
if(XMOGEN_HAVE_STUDIO AND XMOGEN_STUDIO_SOURCES)
  # The CLI's option parser (app/cli/args) is the studio's too.
  add_library(xmogen_studio_app STATIC ${XMOGEN_STUDIO_SOURCES} cli/args.cpp)
  target_include_directories(xmogen_studio_app PUBLIC ${CMAKE_SOURCE_DIR})
  target_link_libraries(xmogen_studio_app PUBLIC xmogen_ui glfw)
  add_executable(xmogen-studio studio/studio_main.cpp)
  target_link_libraries(xmogen-studio PRIVATE xmogen_studio_app)
endif()
