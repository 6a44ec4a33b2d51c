# Tests of geo/: every *_test.cpp here joins the hcpp_geo_tests executable.
file(GLOB HCPP_GEO_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(hcpp_geo_tests ${HCPP_GEO_TESTS})
target_link_libraries(hcpp_geo_tests PRIVATE hcpp_geo GDAL::GDAL ${OpenCV_LIBS} GTest::gtest_main
                      nlohmann_json::nlohmann_json hcpp_warnings)
target_compile_definitions(hcpp_geo_tests PRIVATE HCPP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(hcpp_geo_tests DISCOVERY_TIMEOUT 60)
