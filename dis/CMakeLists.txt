# dis: DIS (IEEE 1278.1-2012, protocol version 7) for a cab: Entity State PDUs encoded and decoded
# (pdu.*), the terrain's geo-reference to geocentric coordinates (geodesy.*), dead reckoning
# (dead_reckoning.*), when to send (sender.*), the other simulators' entities in a session
# (entities.*). cabsim_dis needs sim/core only; its session part (session_part.*, the UDP socket on
# Boost.Asio; entity_bodies.*, the entities as kinematic bodies in Bullet) is cabsim_dis_part.
add_library(cabsim_dis pdu.cpp geodesy.cpp dead_reckoning.cpp entity_types.cpp sender.cpp entities.cpp)
target_link_libraries(cabsim_dis PUBLIC cabsim_core)

add_library(cabsim_dis_part session_part.cpp entity_bodies.cpp)
target_link_libraries(cabsim_dis_part PUBLIC cabsim_session PRIVATE cabsim_dis CLI11::CLI11 Boost::system)
