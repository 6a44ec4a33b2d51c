add_library(hcpp_grid STATIC
  atomic_file.cpp
  checksum.cpp
  gdal_support.cpp
  geo_ref.cpp
  map_format.cpp
  move.cpp
  process_memory.cpp
  route.cpp
  settings_registry.cpp
  task_map.cpp
  taskmap_geotiff.cpp
)
target_include_directories(hcpp_grid PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hcpp_grid PUBLIC GDAL::GDAL nlohmann_json::nlohmann_json PRIVATE hcpp_warnings)
