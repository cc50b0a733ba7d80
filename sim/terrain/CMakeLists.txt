add_library(cabsim_terrain heightmap.cpp surfaces.cpp terrain.cpp)
target_link_libraries(cabsim_terrain PUBLIC cabsim_core PRIVATE PNG::PNG)
