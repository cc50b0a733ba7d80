add_library(cabsim_session scenario.cpp scripted_inputs.cpp csv_logger.cpp recording.cpp session.cpp condition.cpp exercise_def.cpp exercise.cpp exercise_report.cpp scenario_objects.cpp report_files.cpp exercise_part.cpp)
target_link_libraries(cabsim_session PUBLIC cabsim_core cabsim_terrain cabsim_vehicle nlohmann_json::nlohmann_json PRIVATE CLI11::CLI11)
