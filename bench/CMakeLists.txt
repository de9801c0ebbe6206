# Benchmarks (Google Benchmark). Peers (PCL) are optional: installed by `scripts/install-deps.sh
# --bench`, used only here, never by the library.
find_package(benchmark REQUIRED)
# PCL's own CMake config pulls in VTK (whose Debian config has a broken MPI target), so the two
# libraries the benchmarks need are located directly.
find_path(PCL_INCLUDE_DIR pcl/io/pcd_io.h PATH_SUFFIXES pcl-1.13 pcl-1.14 pcl-1.12)
find_library(PCL_IO_LIBRARY pcl_io)
find_library(PCL_COMMON_LIBRARY pcl_common)
if(PCL_INCLUDE_DIR AND PCL_IO_LIBRARY AND PCL_COMMON_LIBRARY)
  set(PCL_FOUND TRUE)
  set(PCL_INCLUDE_DIRS ${PCL_INCLUDE_DIR})
  set(PCL_LIBRARIES ${PCL_IO_LIBRARY} ${PCL_COMMON_LIBRARY})
endif()

add_library(hemline_bench_util INTERFACE)
target_include_directories(hemline_bench_util INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hemline_bench_util INTERFACE benchmark::benchmark)

add_executable(pcd_read_bench pcd_read_bench.cpp)
target_link_libraries(pcd_read_bench PRIVATE hemline::io hemline_bench_util)
target_compile_definitions(pcd_read_bench PRIVATE
  HEMLINE_DEFAULT_SHARED_DATA="${HEMLINE_DEFAULT_SHARED_DATA}")
hemline_target_warnings(pcd_read_bench)
if(PCL_FOUND)
  message(STATUS "bench: PCL found (${PCL_INCLUDE_DIR}); peer comparisons enabled")
  target_compile_definitions(pcd_read_bench PRIVATE HEMLINE_BENCH_PCL=1)
  target_include_directories(pcd_read_bench SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
  target_link_libraries(pcd_read_bench PRIVATE ${PCL_LIBRARIES})
else()
  message(STATUS "bench: PCL not found; peer comparisons disabled (scripts/install-deps.sh --bench)")
endif()

add_executable(filter_bench filter_bench.cpp)
target_link_libraries(filter_bench PRIVATE hemline::filter hemline::io hemline_bench_util)
target_compile_definitions(filter_bench PRIVATE HEMLINE_DEFAULT_SHARED_DATA="${HEMLINE_DEFAULT_SHARED_DATA}"
                                                HEMLINE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
hemline_target_warnings(filter_bench)
if(PCL_FOUND)
  target_compile_definitions(filter_bench PRIVATE HEMLINE_BENCH_PCL=1)
  target_include_directories(filter_bench SYSTEM PRIVATE ${PCL_INCLUDE_DIRS} /usr/include/eigen3)
  find_library(PCL_FILTERS_LIBRARY pcl_filters)
  target_link_libraries(filter_bench PRIVATE ${PCL_FILTERS_LIBRARY} ${PCL_LIBRARIES})
endif()

add_executable(model_bench model_bench.cpp)
target_link_libraries(model_bench PRIVATE hemline::model hemline_bench_util)
hemline_target_warnings(model_bench)

# pagmo's CMA-ES as a peer of `hemline policy pipe` (bench/cmaes_bench.sh); optional.
find_path(PAGMO_INCLUDE_DIR pagmo/algorithms/cmaes.hpp)
find_library(PAGMO_LIBRARY pagmo)
find_package(Threads)
if(PAGMO_INCLUDE_DIR AND PAGMO_LIBRARY)
  message(STATUS "bench: pagmo found; bench/pagmo_pipe enabled")
  add_executable(pagmo_pipe pagmo_pipe.cpp)
  target_include_directories(pagmo_pipe SYSTEM PRIVATE ${PAGMO_INCLUDE_DIR})
  target_link_libraries(pagmo_pipe PRIVATE ${PAGMO_LIBRARY} Eigen3::Eigen Threads::Threads)
else()
  message(STATUS "bench: pagmo not found; pagmo_pipe disabled (scripts/install-deps.sh --bench)")
endif()

# Cloth: hemline's XPBD against Bullet's classic soft body (optional peer, libbullet-dev).
add_executable(sim_bench sim_bench.cpp)
target_link_libraries(sim_bench PRIVATE hemline::sim hemline_bench_util)
hemline_target_warnings(sim_bench)
find_path(BULLET_INCLUDE_DIR btBulletDynamicsCommon.h PATH_SUFFIXES bullet)
find_library(BULLET_SOFT_LIBRARY BulletSoftBody)
find_library(BULLET_DYNAMICS_LIBRARY BulletDynamics)
find_library(BULLET_COLLISION_LIBRARY BulletCollision)
find_library(BULLET_MATH_LIBRARY LinearMath)
if(BULLET_INCLUDE_DIR AND BULLET_SOFT_LIBRARY AND BULLET_DYNAMICS_LIBRARY AND BULLET_COLLISION_LIBRARY
   AND BULLET_MATH_LIBRARY)
  message(STATUS "bench: Bullet found; sim_bench compares with its soft body")
  target_compile_definitions(sim_bench PRIVATE HEMLINE_BENCH_BULLET=1)
  target_include_directories(sim_bench SYSTEM PRIVATE ${BULLET_INCLUDE_DIR})
  target_link_libraries(sim_bench PRIVATE ${BULLET_SOFT_LIBRARY} ${BULLET_DYNAMICS_LIBRARY}
                                          ${BULLET_COLLISION_LIBRARY} ${BULLET_MATH_LIBRARY})
else()
  message(STATUS "bench: Bullet not found; sim_bench without peer (scripts/install-deps.sh --bench)")
endif()

# Virtual Kinect: hemline's rasteriser against Embree 3 ray casting (optional peer, libembree-dev).
add_executable(kinect_bench kinect_bench.cpp)
find_package(OpenMP REQUIRED)
target_link_libraries(kinect_bench PRIVATE hemline::sim hemline_bench_util OpenMP::OpenMP_CXX)
hemline_target_warnings(kinect_bench)
find_path(EMBREE_INCLUDE_DIR embree3/rtcore.h)
find_library(EMBREE_LIBRARY embree3)
if(EMBREE_INCLUDE_DIR AND EMBREE_LIBRARY)
  message(STATUS "bench: Embree found; kinect_bench compares with Embree ray casting")
  target_compile_definitions(kinect_bench PRIVATE HEMLINE_BENCH_EMBREE=1)
  target_include_directories(kinect_bench SYSTEM PRIVATE ${EMBREE_INCLUDE_DIR})
  target_link_libraries(kinect_bench PRIVATE ${EMBREE_LIBRARY})
else()
  message(STATUS "bench: Embree not found; kinect_bench without peer (scripts/install-deps.sh --bench)")
endif()

add_executable(detect_bench detect_bench.cpp)
target_link_libraries(detect_bench PRIVATE hemline::detect hemline::sim hemline_bench_util
                                           opencv::core opencv::imgproc)
hemline_target_warnings(detect_bench)
