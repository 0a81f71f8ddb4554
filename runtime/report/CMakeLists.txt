# tess_report: PNG plots drawn with OpenCV, HTML pages and CSV tables (depends on OpenCV only).
file(GLOB sources CONFIGURE_DEPENDS src/*.cpp)
add_library(tess_report STATIC ${sources})
target_include_directories(tess_report PUBLIC include)
target_link_libraries(tess_report PUBLIC tess_base ${OpenCV_LIBS})
