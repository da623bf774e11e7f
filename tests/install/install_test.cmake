# ctest fchps.install: installs the build tree into PREFIX (inside the build
# tree), builds the consumer project against it, runs it (a composed circuit
# against its analytic solution), and checks that the installed program and
# the installed Python package find their scenario files under the prefix.
# cmake -DBUILD_DIR=... -DPREFIX=... -DSOURCE_DIR=... -DPYTHON=... -DSANITIZE=... -P install_test.cmake
function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE status OUTPUT_VARIABLE out ERROR_VARIABLE err)
  message(STATUS "${ARGN}\n${out}${err}")
  if(NOT status EQUAL 0)
    message(FATAL_ERROR "failed (${status}): ${ARGN}")
  endif()
  set(output "${out}" PARENT_SCOPE)
endfunction()

file(REMOVE_RECURSE ${PREFIX} ${PREFIX}-consumer)
run(${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${PREFIX})
foreach(f include/fchps/framework/model.hpp include/fchps/app/run.hpp lib/cmake/fchps/fchpsConfig.cmake
          share/fchps/scenarios/sim1.toml share/fchps/models/rc-circuit.toml share/fchps/data/pulse_profile.csv
          bin/fchps)
  if(NOT EXISTS ${PREFIX}/${f})
    message(FATAL_ERROR "not installed: ${PREFIX}/${f}")
  endif()
endforeach()

# A consumer project: only the prefix is known to it (and, for a sanitizer
# build, the sanitizer flags its libraries were built with).
set(flags "")
if(SANITIZE)
  set(flags -DCMAKE_CXX_FLAGS=-fsanitize=address,undefined -DCMAKE_EXE_LINKER_FLAGS=-fsanitize=address,undefined)
endif()
run(${CMAKE_COMMAND} -S ${SOURCE_DIR}/tests/install/consumer -B ${PREFIX}-consumer -DCMAKE_PREFIX_PATH=${PREFIX}
    -DCMAKE_BUILD_TYPE=Release ${flags})
run(${CMAKE_COMMAND} --build ${PREFIX}-consumer)
run(${PREFIX}-consumer/rc_discharge ${PREFIX}/share/fchps/scenarios)

# The installed program lists the installed scenarios (not the source tree's) ...
run(${CMAKE_COMMAND} -E env --unset=FCHPS_SCENARIO_DIR --unset=FCHPS_MODEL_DIR ${PREFIX}/bin/fchps list)
if(NOT output MATCHES "${PREFIX}/share/fchps/scenarios/sim1.toml" OR NOT output MATCHES "${PREFIX}/share/fchps/models/rc-circuit.toml")
  message(FATAL_ERROR "the installed fchps does not list its installed scenario and model files")
endif()
# ... and FCHPS_SCENARIO_DIR still overrides.
run(${CMAKE_COMMAND} -E env FCHPS_SCENARIO_DIR=${SOURCE_DIR}/systems/scenarios ${PREFIX}/bin/fchps list)
if(NOT output MATCHES "${SOURCE_DIR}/systems/scenarios/sim1.toml")
  message(FATAL_ERROR "FCHPS_SCENARIO_DIR does not override the installed scenario folder")
endif()

# The installed Python package, from the prefix's site-packages.
if(PYTHON)
  file(GLOB site LIST_DIRECTORIES true ${PREFIX}/lib/python3*/site-packages)
  run(${CMAKE_COMMAND} -E env PYTHONPATH=${site} ${PYTHON} -c
      "import fchps, math; assert fchps.scenario_dir() == '${PREFIX}/share/fchps/scenarios', fchps.scenario_dir(); r = fchps.run('rc-circuit', set={'run.t_end_s': 1}); v = r['c.v'][-1]; assert abs(v - 10 * (1 - math.exp(-1))) < 1e-4 * 10, v; print('python', fchps.__version__, v)")
endif()
