# geo/: raster and vector inputs -> task map (GDAL, PROJ, OpenCV), and exports/pictures of routes.
# Depends on grid only. Every .cpp in this folder belongs to the library, so new files need no edit.
file(GLOB HCPP_GEO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(hcpp_geo STATIC ${HCPP_GEO_SOURCES})
target_include_directories(hcpp_geo SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(hcpp_geo PUBLIC hcpp_grid PRIVATE PROJ::proj ${OpenCV_LIBS} hcpp_warnings)

# The seeded generator of sample_data/ (see sample_data/README.md).
add_executable(hcpp_make_sample_data tools/make_sample_data.cpp)
target_link_libraries(hcpp_make_sample_data PRIVATE hcpp_grid hcpp_warnings)
