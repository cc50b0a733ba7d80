# render/: the image generator. OpenSceneGraph on OpenGL; headless through EGL (STACK.md).
find_package(OpenSceneGraph 3.6 REQUIRED COMPONENTS osgViewer osgDB osgGA osgUtil)
set(OpenGL_GL_PREFERENCE GLVND)
find_package(OpenGL REQUIRED COMPONENTS OpenGL EGL)
find_package(X11 REQUIRED)  # the live display's windows (window_targets.cpp)
# Video export: the system's libav (Debian's FFmpeg libraries).
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBAV REQUIRED IMPORTED_TARGET GLOBAL libavcodec libavformat libavutil libswscale)

add_library(cabsim_render
  egl_window.cpp channel_renderer.cpp channel_context.cpp scene_geometry.cpp roam_terrain.cpp rut_patches.cpp hud.cpp wheel_meshes.cpp views.cpp frame_export.cpp video_writer.cpp cli.cpp bench_figures.cpp
  scene_state.cpp live_display.cpp window_targets.cpp)
target_include_directories(cabsim_render SYSTEM PRIVATE ${OPENSCENEGRAPH_INCLUDE_DIRS})
target_link_libraries(cabsim_render
  PUBLIC cabsim_core cabsim_terrain cabsim_calibration CLI11::CLI11
  PRIVATE ${OPENSCENEGRAPH_LIBRARIES} OpenGL::OpenGL OpenGL::EGL PkgConfig::LIBAV X11::X11)

# What the render room adds to a session (sim/app/session_parts.cpp lists it): the glue that
# hands the session's state to the renderer, apart from cabsim_render, which reads no session.
add_library(cabsim_render_part session_part.cpp session_scene.cpp)
target_link_libraries(cabsim_render_part PUBLIC cabsim_session PRIVATE cabsim_render cabsim_calibration CLI11::CLI11)
