# persuade::analysis: gaze input, fixations, ROI metrics, statistics, reports.
# No GL or device headers here.
find_package(Boost 1.74 REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(nlohmann_json REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)

set(ANALYSIS_SOURCES)
include(sources.cmake)
if(NOT ANALYSIS_SOURCES)
  return()  # nothing built yet in this module
endif()
persuade_module(analysis
  SOURCES ${ANALYSIS_SOURCES}
  PUBLIC_DEPS persuade::core
  PRIVATE_DEPS persuade::store Boost::boost ${OpenCV_LIBS} nlohmann_json::nlohmann_json)
target_include_directories(persuade_analysis SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
# Statistics: Eigen for the least-squares ANOVA models (private, kept out of headers).
target_link_libraries(persuade_analysis PRIVATE Eigen3::Eigen)
# Mixed models: NLopt's BOBYQA minimises lme4's profiled deviance (private).
find_package(NLopt REQUIRED)
target_link_libraries(persuade_analysis PRIVATE NLopt::nlopt)
