# geo/: raster and vector inputs -> task map (GDAL, PROJ, OpenCV). Depends on grid only.
add_library(hcpp_geo STATIC
  geo.cpp
)
target_link_libraries(hcpp_geo PUBLIC hcpp_grid PRIVATE PROJ::proj ${OpenCV_LIBS} hcpp_warnings)
