# ui: the studio's panels (Dear ImGui 1.86 from Debian, pkg-config imgui) and its controller
# (document, background jobs, autosave) over models/ and render/.
file(GLOB XMOGEN_UI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(xmogen_ui STATIC ${XMOGEN_UI_SOURCES})
target_include_directories(xmogen_ui PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(xmogen_ui PUBLIC xmogen_render xmogen_models PkgConfig::IMGUI ${CMAKE_DL_LIBS})
# Only motion_service.cpp includes LibTorch; the precompiled header spares the rest nothing, so
# none here (the models library has its own).
