# The command-line tool links core only (models joins it in a later issue); thin main().
file(GLOB XMOGEN_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
add_executable(xmogen xmogen_main.cpp ${XMOGEN_CLI_SOURCES})
target_include_directories(xmogen PRIVATE ${CMAKE_SOURCE_DIR})
target_link_libraries(xmogen PRIVATE xmogen_core)
