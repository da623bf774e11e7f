# `cmake --install <build> --prefix P`: the libraries, the headers under
# include/fchps/, the program, the bundled data (share/fchps: scenario and
# model files, the pulse profile, the plot scripts) and the CMake package
# (lib/cmake/fchps: find_package(fchps) gives fchps::framework,
# fchps::components, fchps::systems, fchps::app, fchps::parallel (the tuner and the
# MPI sweeps, which the program loads when it needs them) and the program fchps::fchps).
include(CMakePackageConfigHelpers)

set(FCHPS_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/fchps)

install(TARGETS fchps_framework fchps_components fchps_systems fchps_app fchps_parallel fchps
        EXPORT fchpsTargets
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
foreach(part IN LISTS FCHPS_PARTS)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/${part}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/fchps/${part}
          FILES_MATCHING PATTERN "*.hpp" PATTERN "scenarios" EXCLUDE PATTERN "models" EXCLUDE
          PATTERN "lapack.hpp" EXCLUDE)  # private to libfchps_components: it needs lapacke.h
endforeach()

set(FCHPS_DATA_DIR ${CMAKE_INSTALL_DATADIR}/fchps)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/systems/scenarios/ DESTINATION ${FCHPS_DATA_DIR}/scenarios)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/systems/models/ DESTINATION ${FCHPS_DATA_DIR}/models)
install(FILES ${PROJECT_SOURCE_DIR}/tests/data/pulse_profile.csv DESTINATION ${FCHPS_DATA_DIR}/data)
install(PROGRAMS ${PROJECT_SOURCE_DIR}/scripts/plot_fchps.py ${PROJECT_SOURCE_DIR}/scripts/plot_robustness.py
                 ${PROJECT_SOURCE_DIR}/scripts/plot_tune.py
        DESTINATION ${FCHPS_DATA_DIR}/scripts)
install(FILES ${PROJECT_SOURCE_DIR}/LICENSE ${PROJECT_SOURCE_DIR}/README.md ${PROJECT_SOURCE_DIR}/CHANGELOG.md
        DESTINATION ${CMAKE_INSTALL_DOCDIR})

install(EXPORT fchpsTargets NAMESPACE fchps:: DESTINATION ${FCHPS_CMAKE_DIR})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/fchpsConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/cmake/fchpsConfig.cmake INSTALL_DESTINATION ${FCHPS_CMAKE_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/cmake/fchpsConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/cmake/fchpsConfig.cmake ${PROJECT_BINARY_DIR}/cmake/fchpsConfigVersion.cmake
        DESTINATION ${FCHPS_CMAKE_DIR})
