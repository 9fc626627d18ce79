# Installing canefollow like a robot package (docs/install.md): the programs and their data,
# the libraries as an exported CMake package (find_package(canefollow)), a systemd unit and
# example udev rules, and the Debian packages CPack makes (`cpack -G DEB` in the build tree).
# Components: "runtime" (programs, data, unit, docs) and "dev" (static libraries, headers, the
# CMake package; installed by cf_library() and backends/seam).
include(CMakePackageConfigHelpers)

# --- The programs and the data they read at run time (apps/canefollow/data_dir.hpp) ---------
install(TARGETS canefollow canefollow-mcu RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
        COMPONENT runtime)
set(CANEFOLLOW_INSTALL_DATADIR ${CMAKE_INSTALL_DATADIR}/canefollow)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/scenarios ${PROJECT_SOURCE_DIR}/config
        DESTINATION ${CANEFOLLOW_INSTALL_DATADIR} COMPONENT runtime)
# The figure and analysis scripts the program runs, and the Foxglove layout (docs/mcap.md).
install(FILES ${PROJECT_SOURCE_DIR}/tools/plot_trial.py
              ${PROJECT_SOURCE_DIR}/tools/analyze_experiment.py
        DESTINATION ${CANEFOLLOW_INSTALL_DATADIR}/tools COMPONENT runtime)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/tools/foxglove
        DESTINATION ${CANEFOLLOW_INSTALL_DATADIR}/tools COMPONENT runtime)
install(FILES ${PROJECT_SOURCE_DIR}/README.md ${PROJECT_SOURCE_DIR}/docs/install.md
        DESTINATION ${CMAKE_INSTALL_DOCDIR} COMPONENT runtime)

# --- systemd unit and udev rules (documented, not run here: docs/install.md) -----------------
# The unit names the installed program by its absolute path, which only the install step
# knows (`cmake --install --prefix`, CPack's /usr): configured then. Not enabled by the package.
# The copy configured here, for the default prefix, is the one CTest verifies.
set(CANEFOLLOW_UNIT_BINDIR ${CMAKE_INSTALL_FULL_BINDIR})
set(CANEFOLLOW_UNIT_DOCDIR ${CMAKE_INSTALL_FULL_DOCDIR})
configure_file(canefollow.service.in ${CMAKE_CURRENT_BINARY_DIR}/canefollow.service @ONLY)
install(CODE "
  set(CANEFOLLOW_UNIT_BINDIR \"\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_BINDIR}\")
  set(CANEFOLLOW_UNIT_DOCDIR \"\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_DOCDIR}\")
  configure_file(\"${CMAKE_CURRENT_SOURCE_DIR}/canefollow.service.in\"
                 \"${CMAKE_CURRENT_BINARY_DIR}/install/canefollow.service\" @ONLY)
  file(INSTALL DESTINATION \"\${CMAKE_INSTALL_PREFIX}/lib/systemd/system\" TYPE FILE
       FILES \"${CMAKE_CURRENT_BINARY_DIR}/install/canefollow.service\")" COMPONENT runtime)
# Examples only: the serial numbers and ports are the robot owner's to fill in.
install(FILES 70-canefollow.rules
        DESTINATION ${CMAKE_INSTALL_DOCDIR}/examples COMPONENT runtime)

# --- The exported CMake package: canefollow::NAME for every library --------------------------
set(CANEFOLLOW_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/canefollow)
set(CANEFOLLOW_OPENCV_COMPONENTS "core imgproc imgcodecs calib3d")
install(EXPORT canefollowTargets NAMESPACE canefollow:: FILE canefollowTargets.cmake
        DESTINATION ${CANEFOLLOW_CMAKE_DIR} COMPONENT dev)
configure_package_config_file(canefollowConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/canefollowConfig.cmake INSTALL_DESTINATION ${CANEFOLLOW_CMAKE_DIR})
# 0.x: a minor version may change the API, so only the same major.minor satisfies a request.
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/canefollowConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/canefollowConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/canefollowConfigVersion.cmake
        DESTINATION ${CANEFOLLOW_CMAKE_DIR} COMPONENT dev)

# --- CPack: two Debian packages, canefollow and canefollow-dev --------------------------------
set(CANEFOLLOW_PACKAGE_MAINTAINER "canefollow maintainers <maintainers@users.noreply.canefollow.example>"
    CACHE STRING "Maintainer field of the Debian packages")
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME canefollow)
set(CPACK_PACKAGE_VENDOR canefollow)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
# No CPACK_PACKAGE_DESCRIPTION_SUMMARY: CPack would put it before each package's own synopsis
# (the first line of CPACK_COMPONENT_<C>_DESCRIPTION).
# The DEB generator's own prefix is /usr (CPACK_PACKAGING_INSTALL_PREFIX unset: set, it would
# also move the source package's files under usr/).
set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_COMPONENTS_ALL runtime dev)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_MAINTAINER ${CANEFOLLOW_PACKAGE_MAINTAINER})
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
set(CPACK_DEBIAN_RUNTIME_PACKAGE_NAME canefollow)
set(CPACK_DEBIAN_RUNTIME_PACKAGE_SECTION science)
# The programs' shared libraries (OpenCV, yaml-cpp, fmt, apriltag, ...) by dpkg-shlibdeps.
set(CPACK_DEBIAN_RUNTIME_PACKAGE_SHLIBDEPS ON)
# The figures and the experiment analysis (tools/*.py); the program runs without them.
set(CPACK_DEBIAN_RUNTIME_PACKAGE_RECOMMENDS
    "python3, python3-numpy, python3-matplotlib, python3-scipy, python3-statsmodels")
set(CPACK_COMPONENT_RUNTIME_DESCRIPTION "close-range human following for a cane-type Mecanum robot
The canefollow program (simulated trials, experiments, the real robot's loop over V4L2
cameras and a serial microcontroller, replay) and canefollow-mcu (the firmware core on the
host), their scenarios and scripts, a systemd unit and example udev rules.")
set(CPACK_DEBIAN_DEV_PACKAGE_NAME canefollow-dev)
set(CPACK_DEBIAN_DEV_PACKAGE_SECTION libdevel)
# The static libraries' own dependencies: the -dev packages find_package(canefollow) finds.
set(CPACK_DEBIAN_DEV_PACKAGE_DEPENDS
    "libeigen3-dev (>= 3.4), libopencv-dev, libyaml-cpp-dev, libfmt-dev, libapriltag-dev")
set(CPACK_COMPONENT_DEV_DESCRIPTION "canefollow libraries: static libraries, headers, CMake package
The canefollow libraries (geometry, kinematics, protocol, perception, fusion, control,
metrics, mcap, config, firmware, the backends and the following loop) as static libraries
with their headers and a CMake package: find_package(canefollow) gives canefollow::NAME.")
# `cpack --config CPackSourceConfig.cmake`: the sources without build trees, runs or npm modules.
set(CPACK_SOURCE_GENERATOR TGZ)
set(CPACK_SOURCE_IGNORE_FILES "/\\.git/" "/build/" "/runs/" "/node_modules/")
include(CPack)

# --- Tests (docs/install.md) ---------------------------------------------------------------
# The release tree only: a sanitizer build's static libraries need the sanitizers in the
# consumer too, and a package of the sanitized programs is nobody's package.
if(CANEFOLLOW_SANITIZE)
  return()
endif()
# Both install the build tree (its install_manifest.txt is shared): one at a time.
set(CANEFOLLOW_PACKAGING_TMP ${CMAKE_CURRENT_BINARY_DIR}/test_tmp)
# `cmake --install` into a fresh prefix, a consumer project built against it with
# find_package(canefollow), and the installed program finding its data under share/.
add_test(NAME packaging_install_consumer
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test/install_test.sh ${CMAKE_COMMAND}
          ${CMAKE_BINARY_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/consumer ${CANEFOLLOW_PACKAGING_TMP}/install
          ${CMAKE_GENERATOR} ${CMAKE_CXX_COMPILER})
# `cpack -G DEB`, the packages unpacked (dpkg-deb -x) and installed into a throwaway root with
# its own dpkg database (dpkg --root), never on this machine.
add_test(NAME packaging_deb
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test/deb_test.sh ${CMAKE_CPACK_COMMAND}
          ${CMAKE_BINARY_DIR} ${PROJECT_VERSION} ${CANEFOLLOW_PACKAGING_TMP}/deb)
set_tests_properties(packaging_install_consumer packaging_deb PROPERTIES
  LABELS "e2e;package" RESOURCE_LOCK canefollow_install TIMEOUT 300)
# The unit's syntax and references (systemd-analyze verify), when systemd-analyze is here.
find_program(CANEFOLLOW_SYSTEMD_ANALYZE systemd-analyze)
if(CANEFOLLOW_SYSTEMD_ANALYZE)
  add_test(NAME packaging_systemd_verify
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test/systemd_verify.sh ${CANEFOLLOW_SYSTEMD_ANALYZE}
            ${CMAKE_CURRENT_BINARY_DIR}/canefollow.service $<TARGET_FILE:canefollow>
            ${CANEFOLLOW_PACKAGING_TMP}/systemd)
  set_tests_properties(packaging_systemd_verify PROPERTIES LABELS "package" SKIP_RETURN_CODE 77)
endif()
