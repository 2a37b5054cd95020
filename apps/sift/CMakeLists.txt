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
  cmd_explore.cpp
  cmd_optimize.cpp
  ranks.cpp
)
target_link_libraries(sift PRIVATE sift_dem sift_io sift_stats sift_core CLI11::CLI11 nlohmann_json::nlohmann_json)
target_link_libraries(sift PRIVATE sift_calibration sift_models)
target_link_libraries(sift PRIVATE sift_report sift_workflows)
if(SIFT_MPI)
  # Studies over MPI ranks (apps/sift/ranks.hpp); the engine itself stays MPI-free.
  target_link_libraries(sift PRIVATE MPI::MPI_CXX)
  target_compile_definitions(sift PRIVATE SIFT_WITH_MPI)
endif()
