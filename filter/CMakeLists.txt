# persuade::filter: meshes, curvature, saliency, ROI, persuasion and Gaussian
# filters. Eigen and packaged libraries only; no GL, device or analysis code.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenMP)

set(FILTER_SOURCES)
include(sources.cmake)
if(NOT FILTER_SOURCES)
  return()  # nothing built yet in this module
endif()
persuade_module(filter
  SOURCES ${FILTER_SOURCES}
  PUBLIC_DEPS persuade::core Eigen3::Eigen)
if(OpenMP_CXX_FOUND)
  target_link_libraries(persuade_filter PUBLIC OpenMP::OpenMP_CXX)
endif()
