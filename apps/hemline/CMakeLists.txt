add_executable(hemline main.cpp cmd_info.cpp cmd_convert.cpp cmd_demo.cpp cmd_filter.cpp cmd_model.cpp cmd_policy.cpp cmd_policy_study.cpp cmd_policy_cap.cpp cmd_sim.cpp cmd_detect.cpp cmd_task.cpp cmd_merge.cpp cmd_head.cpp summary.cpp)
target_link_libraries(hemline PRIVATE hemline::io hemline::filter hemline::model hemline::policy hemline::sim hemline::detect hemline::task hemline::head nlohmann_json::nlohmann_json
                                      opencv::core opencv::imgcodecs opencv::imgproc)
target_compile_definitions(hemline PRIVATE
  HEMLINE_VERSION="${PROJECT_VERSION}"
  HEMLINE_DEFAULT_SHARED_DATA="${HEMLINE_DEFAULT_SHARED_DATA}")
hemline_target_warnings(hemline)
