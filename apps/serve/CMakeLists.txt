# dasray serve (issue 8): Boost.Beast (header-only in Boost 1.74) for HTTP + WebSocket,
# libjpeg-turbo for moving frames, and the page under web/ compiled in. DASRAY_BUILD_SERVE=OFF
# builds everything else without Boost or turbojpeg (the CLI then has no `serve`).
find_package(Boost 1.74 REQUIRED)
find_package(Threads REQUIRED)
find_path(TURBOJPEG_INCLUDE_DIR turbojpeg.h REQUIRED)
find_library(TURBOJPEG_LIBRARY turbojpeg REQUIRED)
set(web_dir ${PROJECT_SOURCE_DIR}/web)
file(GLOB dasray_web_files CONFIGURE_DEPENDS RELATIVE ${web_dir} ${web_dir}/*.html ${web_dir}/*.js ${web_dir}/*.css)
string(REPLACE ";" "," dasray_web_list "${dasray_web_files}")
set(dasray_web_paths ${dasray_web_files})
list(TRANSFORM dasray_web_paths PREPEND ${web_dir}/)
add_custom_command(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/embedded_assets.cpp
  COMMAND ${CMAKE_COMMAND} -DSRC_DIR=${web_dir} "-DFILES=${dasray_web_list}"
    -DOUT=${CMAKE_CURRENT_BINARY_DIR}/embedded_assets.cpp -P ${PROJECT_SOURCE_DIR}/cmake/embed_assets.cmake
  DEPENDS ${dasray_web_paths} ${PROJECT_SOURCE_DIR}/cmake/embed_assets.cmake
  COMMENT "Embedding web/ into dasray serve" VERBATIM)
file(GLOB dasray_serve_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(dasray_serve STATIC ${dasray_serve_sources} ${CMAKE_CURRENT_BINARY_DIR}/embedded_assets.cpp)
target_include_directories(dasray_serve PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} PRIVATE ${TURBOJPEG_INCLUDE_DIR})
target_link_libraries(dasray_serve PUBLIC dasray Boost::headers Threads::Threads nlohmann_json::nlohmann_json
  PRIVATE ${TURBOJPEG_LIBRARY} PNG::PNG dasray_warnings)
