add_executable(sift
  main.cpp
  cmd_attempts.cpp
  cmd_bench.cpp
  cmd_contact.cpp
  cmd_simulate.cpp
  cmd_fit.cpp
  cmd_predict.cpp
  cmd_report.cpp
  cmd_passage.cpp
  cmd_study.cpp
  run_json.cpp
)
target_link_libraries(sift PRIVATE sift_dem sift_core CLI11::CLI11 nlohmann_json::nlohmann_json)
target_link_libraries(sift PRIVATE sift_calibration sift_models)
target_link_libraries(sift PRIVATE sift_report)
