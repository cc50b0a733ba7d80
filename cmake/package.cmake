# Installation and the Debian package. The layout is relative, so a prefix can be moved:
#   P/bin/cabsim
#   P/share/cabsim/content       vehicles, terrains, scenarios, exercises, sounds, the console page
#   P/share/cabsim/shaders       GLSL read by render/ at run time
#   P/share/cabsim/calibration   the cab's calibration (cab, platform, washout, sound, inputs)
# cabsim finds P/share/cabsim from its own folder (sim/core/paths.hpp). A site's own calibration
# (a tuned washout.toml, the console's washout form) lives in the folder cabsim is started from:
# ./calibration/washout.toml there is read before the installed one (README, "Installing").
include(GNUInstallDirs)
set(CABSIM_INSTALL_DATA ${CMAKE_INSTALL_DATADIR}/cabsim)

install(TARGETS cabsim RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# Data only: the generators and build files beside the content stay in the source tree.
install(DIRECTORY content/ DESTINATION ${CABSIM_INSTALL_DATA}/content
        PATTERN "*.cpp" EXCLUDE PATTERN "CMakeLists.txt" EXCLUDE)
install(DIRECTORY shaders/ DESTINATION ${CABSIM_INSTALL_DATA}/shaders FILES_MATCHING PATTERN "*.vert" PATTERN "*.frag")
install(DIRECTORY calibration/ DESTINATION ${CABSIM_INSTALL_DATA}/calibration FILES_MATCHING PATTERN "*.toml")
install(FILES README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})

# cpack -G DEB (from the build folder): cabsim_VERSION_Debian-arch.deb installing under /usr, its
# library dependencies found by dpkg-shlibdeps (package dpkg-dev) from the linked program.
set(CPACK_PACKAGE_NAME cabsim)
set(CPACK_PACKAGE_VENDOR "cabsim")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "Motion-platform driving simulator for driver training")
set(CPACK_PACKAGE_CONTACT "cabsim maintainers <cabsim@localhost>")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION misc)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
# Loaded at run time, not linked, so dpkg-shlibdeps cannot see them: Mesa's EGL and GL drivers
# (the offscreen and live channels); chromium only for `cabsim report --out FILE.pdf`.
set(CPACK_DEBIAN_PACKAGE_DEPENDS "libegl-mesa0, libgl1-mesa-dri")
set(CPACK_DEBIAN_PACKAGE_SUGGESTS "chromium")
include(CPack)
