add_library(cabsim_terrain heightmap.cpp surfaces.cpp terrain.cpp roam.cpp cli.cpp soil.cpp deformation.cpp)
target_link_libraries(cabsim_terrain PUBLIC cabsim_core PRIVATE PNG::PNG)
# ROAM/soil room (issue 4): the terrain subcommands (CLI11) and JSON soil files.
target_link_libraries(cabsim_terrain PUBLIC CLI11::CLI11 PRIVATE nlohmann_json::nlohmann_json)
# Importers (issue 4, real formats): VRML 2.0 (zlib for .wrl.gz), Adams RDF, OpenCRG, the
# static-surface index and `cabsim road`.
find_package(ZLIB REQUIRED)
target_sources(cabsim_terrain PRIVATE static_surface.cpp import_vrml.cpp import_rdf.cpp import_crg.cpp road_tool.cpp)
target_link_libraries(cabsim_terrain PRIVATE ZLIB::ZLIB)
# Linked into the shared C API library (libcabsim_vehicle_c.so), so built position-independent.
set_target_properties(cabsim_terrain PROPERTIES POSITION_INDEPENDENT_CODE ON)
