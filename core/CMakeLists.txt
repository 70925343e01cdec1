# One static library per responsibility; ulysse_core bundles them.
# Sources are globbed per folder so that adding a file needs no edit here.
function(ulysse_core_part name)
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${name}/*.cc)
  if(srcs)
    add_library(ulysse_core_${name} STATIC ${srcs})
    target_include_directories(ulysse_core_${name} PUBLIC ${ULYSSE_ROOT})
    target_link_libraries(ulysse_core_${name} PUBLIC Eigen3::Eigen ${ARGN})
    set_target_properties(ulysse_core_${name} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  else()  # a part with headers only
    add_library(ulysse_core_${name} INTERFACE)
    target_include_directories(ulysse_core_${name} INTERFACE ${ULYSSE_ROOT})
    target_link_libraries(ulysse_core_${name} INTERFACE Eigen3::Eigen ${ARGN})
  endif()
endfunction()

ulysse_core_part(base)
ulysse_core_part(geometry)
ulysse_core_part(scene ulysse_core_geometry)
ulysse_core_part(io ulysse_core_geometry ulysse_core_scene yaml-cpp opencv_core)
ulysse_core_part(features ulysse_core_geometry opencv_core opencv_imgproc opencv_ximgproc)
ulysse_core_part(estimators ulysse_core_geometry ulysse_core_scene Ceres::ceres)
ulysse_core_part(viz ulysse_core_geometry ulysse_core_scene ulysse_core_features opencv_imgproc)
ulysse_core_part(tracking ulysse_core_geometry ulysse_core_scene ulysse_core_io
  ulysse_core_features ulysse_core_estimators yaml-cpp opencv_core opencv_imgproc)

add_library(ulysse_core INTERFACE)
target_link_libraries(ulysse_core INTERFACE
  ulysse_core_base ulysse_core_geometry ulysse_core_scene ulysse_core_io ulysse_core_features
  ulysse_core_estimators ulysse_core_viz ulysse_core_tracking)
