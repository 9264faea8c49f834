# ctest "install: ...": installs the build into a fresh prefix, then checks an installed case
# with the installed program from another working directory.
# -DBUILD=<build dir> -DPREFIX=<empty scratch dir>
file(REMOVE_RECURSE "${PREFIX}")
execute_process(COMMAND ${CMAKE_COMMAND} --install "${BUILD}" --prefix "${PREFIX}"
                RESULT_VARIABLE rc OUTPUT_QUIET)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "cmake --install failed (${rc})")
endif()
foreach(f bin/softsand share/softsand/cases/ucs_small.yaml share/doc/softsand/README.md
          share/doc/softsand/case_reference.md)
  if(NOT EXISTS "${PREFIX}/${f}")
    message(FATAL_ERROR "not installed: ${f}")
  endif()
endforeach()
file(MAKE_DIRECTORY "${PREFIX}/elsewhere")
# Every case passes check in "cli: every case in cases/ passes check"; here the default case
# and the sweep whose case file lies outside cases/ show that the installed paths resolve.
set(cases "${PREFIX}/share/softsand/cases/ucs_small.yaml" "${PREFIX}/share/softsand/cases/ucs_sweep_mini.yaml")
foreach(c ${cases})
  execute_process(COMMAND "${PREFIX}/bin/softsand" check "${c}"
                  WORKING_DIRECTORY "${PREFIX}/elsewhere" RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "installed softsand check ${c} exited ${rc}: ${out}${err}")
  endif()
endforeach()
file(GLOB left "${PREFIX}/elsewhere/*")
if(left)
  message(FATAL_ERROR "check wrote into the working directory: ${left}")
endif()
file(REMOVE_RECURSE "${PREFIX}")
