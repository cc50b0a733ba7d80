add_library(cabsim_terrain heightmap.cpp surfaces.cpp terrain.cpp roam.cpp cli.cpp soil.cpp deformation.cpp)
target_link_libraries(cabsim_terrain PUBLIC cabsim_core PRIVATE PNG::PNG)
# ROAM/soil room (issue 4): the terrain subcommands (CLI11) and JSON soil files.
target_link_libraries(cabsim_terrain PUBLIC CLI11::CLI11 PRIVATE nlohmann_json::nlohmann_json)
