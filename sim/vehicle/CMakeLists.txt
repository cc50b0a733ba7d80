add_library(cabsim_vehicle
  vehicle_def.cpp simple_tyre.cpp tir_file.cpp magic_formula.cpp powertrain.cpp driveline.cpp powertrain_data.cpp
  physics_world.cpp vehicle.cpp virtual_driver.cpp vehicle_analysis.cpp maneuver.cpp cli.cpp)
target_include_directories(cabsim_vehicle PUBLIC ${BULLET_INCLUDE_DIRS})
target_link_libraries(cabsim_vehicle PUBLIC cabsim_core cabsim_terrain ${BULLET_LIBRARIES} nlohmann_json::nlohmann_json
  CLI11::CLI11)
