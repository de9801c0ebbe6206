hemline_add_module(core
  SOURCES core/cloud.cpp core/pose.cpp core/camera.cpp core/frame.cpp core/mesh.cpp
  PUBLIC_DEPS Eigen3::Eigen)

hemline_add_module(io
  SOURCES io/pcd.cpp io/ply.cpp io/obj.cpp io/image_io.cpp io/camera_json.cpp io/sequence.cpp
          io/file.cpp io/rgbd.cpp io/output.cpp
  PUBLIC_DEPS hemline::core nlohmann_json::nlohmann_json
  PRIVATE_DEPS liblzf::liblzf PNG::PNG opencv::core opencv::imgcodecs opencv::imgproc)

# urdfdom and orocos-kdl are located directly (their CMake configs are not needed).
find_path(URDFDOM_INCLUDE_DIR urdf_parser/urdf_parser.h)
find_library(URDFDOM_MODEL_LIBRARY urdfdom_model REQUIRED)
find_library(CONSOLE_BRIDGE_LIBRARY console_bridge REQUIRED)  # urdfdom's logging
find_path(KDL_INCLUDE_DIR kdl/tree.hpp REQUIRED)
find_library(KDL_LIBRARY orocos-kdl REQUIRED)
hemline_add_module(vision
  SOURCES vision/plane.cpp vision/corners.cpp vision/segmentation.cpp vision/thinning.cpp
          vision/depth_edges.cpp
  PUBLIC_DEPS hemline::core
  PRIVATE_DEPS opencv::core opencv::imgproc OpenMP::OpenMP_CXX)
# The depth-edge loops vectorize only when the compiler may evaluate square roots and divisions
# of both sides of a select (no errno, no floating-point traps); IEEE results are unchanged.
set_source_files_properties(vision/depth_edges.cpp PROPERTIES COMPILE_OPTIONS
                            "-fno-math-errno;-fno-trapping-math")

# RE2 (linear-time regular expressions) is located through pkg-config (Debian ships no CMake config).
find_package(PkgConfig REQUIRED)
pkg_check_modules(RE2 REQUIRED IMPORTED_TARGET re2)
hemline_add_module(robot
  SOURCES robot/primitive.cpp robot/robot.cpp robot/model.cpp robot/pattern.cpp
  PUBLIC_DEPS hemline::core Eigen3::Eigen
  PRIVATE_DEPS hemline::io pugixml nlohmann_json::nlohmann_json ${URDFDOM_MODEL_LIBRARY} ${KDL_LIBRARY}
               ${CONSOLE_BRIDGE_LIBRARY} PkgConfig::RE2)
target_include_directories(hemline_robot SYSTEM PRIVATE ${URDFDOM_INCLUDE_DIR} ${KDL_INCLUDE_DIR})

hemline_add_module(filter
  SOURCES filter/primitive_file.cpp filter/config.cpp filter/filter.cpp filter/tabletop.cpp filter/self_filter.cpp
  PUBLIC_DEPS hemline::core hemline::robot hemline::vision
  PRIVATE_DEPS hemline::io pugixml nlohmann_json::nlohmann_json OpenMP::OpenMP_CXX)

hemline_add_module(topology
  SOURCES topology/curves.cpp topology/cycles.cpp topology/skeleton_graph.cpp
  PUBLIC_DEPS hemline::core)

hemline_add_module(model
  SOURCES model/constraints.cpp model/abcm.cpp model/experiments.cpp
  PUBLIC_DEPS hemline::core hemline::topology)

hemline_add_module(detect
  SOURCES detect/turning.cpp detect/garment_template.cpp detect/spread.cpp detect/figures.cpp
          detect/photo.cpp detect/initial_models.cpp detect/held.cpp detect/grasp.cpp detect/look.cpp
  PUBLIC_DEPS hemline::core hemline::robot hemline::vision hemline::topology hemline::model
  PRIVATE_DEPS hemline::io opencv::core opencv::imgproc nlohmann_json::nlohmann_json)
target_compile_definitions(hemline_detect PRIVATE HEMLINE_DATA_DIR="${PROJECT_SOURCE_DIR}/data")

hemline_add_module(policy
  SOURCES policy/cmaes.cpp policy/surrogate.cpp policy/bspline.cpp policy/toy.cpp policy/study.cpp
  PUBLIC_DEPS hemline::core Eigen3::Eigen)

hemline_add_module(head
  SOURCES head/ellipsoid.cpp head/coordinates.cpp head/policy_path.cpp head/fit.cpp
  PUBLIC_DEPS hemline::core hemline::robot hemline::policy Eigen3::Eigen)

hemline_add_module(sim
  SOURCES sim/mesh_topology.cpp sim/garment.cpp sim/colliders.cpp sim/constraint_order.cpp sim/cloth.cpp
          sim/render.cpp sim/kinect.cpp sim/robot.cpp sim/scene.cpp sim/workcell.cpp
          sim/script.cpp sim/cell.cpp sim/synthetic.cpp
  PUBLIC_DEPS hemline::core hemline::robot Eigen3::Eigen
  PRIVATE_DEPS hemline::io opencv::core opencv::imgproc OpenMP::OpenMP_CXX
               nlohmann_json::nlohmann_json)
target_compile_definitions(hemline_sim PRIVATE HEMLINE_DATA_DIR="${PROJECT_SOURCE_DIR}/data")

hemline_add_module(task
  SOURCES task/held_trial.cpp task/held_study.cpp task/runner.cpp task/cap_trial.cpp task/cap_learning.cpp
          task/spread_study.cpp task/policy_study.cpp task/head_study.cpp
  PUBLIC_DEPS hemline::core hemline::robot hemline::sim hemline::detect hemline::policy hemline::head
  PRIVATE_DEPS hemline::io hemline::filter nlohmann_json::nlohmann_json)
