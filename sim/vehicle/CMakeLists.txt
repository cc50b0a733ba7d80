add_library(cabsim_vehicle
  vehicle_def.cpp axle_tyres.cpp simple_tyre.cpp tir_file.cpp magic_formula.cpp powertrain.cpp driveline.cpp
  physics_world.cpp vehicle.cpp wheel_model.cpp flasher.cpp virtual_driver.cpp vehicle_analysis.cpp maneuver.cpp tyre_eval.cpp cli.cpp)
target_include_directories(cabsim_vehicle PUBLIC ${BULLET_INCLUDE_DIRS})
target_link_libraries(cabsim_vehicle PUBLIC cabsim_core cabsim_terrain ${BULLET_LIBRARIES} nlohmann_json::nlohmann_json
  CLI11::CLI11)

# The C API for outside tools (HWIL: the vehicle model alone, stepped by the caller). A shared
# library that exports only the cabsim_* functions of c_api.h: everything else, the static
# libraries linked into it included, is hidden so that it cannot clash with the host program.
set_target_properties(cabsim_vehicle PROPERTIES POSITION_INDEPENDENT_CODE ON)
add_library(cabsim_vehicle_c SHARED c_api.cpp)
target_link_libraries(cabsim_vehicle_c PRIVATE cabsim_vehicle)
target_include_directories(cabsim_vehicle_c INTERFACE ${PROJECT_SOURCE_DIR})
target_compile_definitions(cabsim_vehicle_c PRIVATE CABSIM_BUILDING_C_API)
set_target_properties(cabsim_vehicle_c PROPERTIES C_VISIBILITY_PRESET hidden CXX_VISIBILITY_PRESET hidden
                                                  VISIBILITY_INLINES_HIDDEN ON)
target_link_options(cabsim_vehicle_c PRIVATE "LINKER:--exclude-libs,ALL" "LINKER:--no-undefined")
