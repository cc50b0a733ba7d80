# Per-installation geometry (cab.toml) and the engineer tools' geometry code: the screen frusta by
# Kooima's generalized perspective projection. No GL here; render/ draws with it.
add_library(cabsim_calibration cab.cpp)
target_link_libraries(cabsim_calibration PUBLIC cabsim_core Eigen3::Eigen nlohmann_json::nlohmann_json)
