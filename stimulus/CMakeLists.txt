# persuade::stimulus: offscreen renderer (EGL / GLFW, OpenGL 3.3 core),
# suggestive contours, ROI masks, the region selector and the presenter.
# GL, EGL, GLFW and OpenCV stay out of the public headers; GLFW and X11
# calls only in src/glfw_*.cpp (the windows: presenter, gaze monitor, region
# selector, hidden context), EGL only in gl_context_egl.cpp.
find_package(OpenGL REQUIRED COMPONENTS OpenGL EGL)
find_package(glfw3 3.3 REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs aruco)
find_package(OpenMP)
find_package(X11 REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)

persuade_module(stimulus
  SOURCES
    src/curvature_tensor.cpp
    src/gl.cpp
    src/grey_coverage.cpp
    src/gl_context.cpp
    src/gl_context_egl.cpp
    src/glfw_gaze_monitor.cpp
    src/glfw_presenter.cpp
    src/glfw_region_selector.cpp
    src/glfw_window.cpp
    src/headless_presenter.cpp
    src/image.cpp
    src/image_set.cpp
    src/presenter.cpp
    src/renderer.cpp
    src/renderer_draw.cpp
    src/renderer_readback.cpp
    src/renderer_resources.cpp
    src/renderer_shaders.cpp
    src/roi_selection.cpp
    src/surface_markers.cpp
  PUBLIC_DEPS persuade::core Eigen3::Eigen
  PRIVATE_DEPS OpenGL::OpenGL OpenGL::EGL glfw X11::X11 opencv_core opencv_imgproc opencv_imgcodecs opencv_aruco)
if(TARGET persuade_filter)
  target_link_libraries(persuade_stimulus PUBLIC persuade::filter)
else()
  # filter has no sources yet on this branch: use its headers only.
  target_include_directories(persuade_stimulus PUBLIC ${PROJECT_SOURCE_DIR}/filter/include)
endif()
target_include_directories(persuade_stimulus SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
if(OpenMP_CXX_FOUND)
  target_link_libraries(persuade_stimulus PRIVATE OpenMP::OpenMP_CXX)
endif()
