# ig/: the image generator on a PC of its own (`cabsim ig`): joins the classroom (Cyclone DDS),
# follows one cab's entity state and the other cabs, and draws that cab's named screens with the
# render room's ChannelRenderer. It links both rooms (the classroom does not include render/,
# render/ does not know DDS), so it is built only when the build has both.
find_package(OpenSceneGraph 3.6 REQUIRED COMPONENTS osgViewer)
add_library(cabsim_ig image_generator.cpp cli.cpp)
target_include_directories(cabsim_ig SYSTEM PRIVATE ${OPENSCENEGRAPH_INCLUDE_DIRS})
target_link_libraries(cabsim_ig
  PUBLIC cabsim_core CLI11::CLI11
  PRIVATE cabsim_classroom cabsim_render cabsim_render_part cabsim_session cabsim_calibration ${OPENSCENEGRAPH_LIBRARIES})
