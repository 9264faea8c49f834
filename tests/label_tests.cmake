# Included by ctest (TEST_INCLUDE_FILES, after doctest's list of the executable's cases):
# gives every case of SOFTSAND_LABEL_EXE the ctest label of its doctest suite, read from
# the executable itself (--list-test-cases --test-suite=S lists whole names, commas kept).
foreach(suite unit physics apps)
  execute_process(COMMAND "${SOFTSAND_LABEL_EXE}" --list-test-cases --test-suite=${suite}
                  OUTPUT_VARIABLE out RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(WARNING "${SOFTSAND_LABEL_EXE}: cannot list the cases of suite ${suite}")
    continue()
  endif()
  string(REPLACE "\n" ";" lines "${out}")
  set(names)
  foreach(line IN LISTS lines)
    if(line STREQUAL "" OR line MATCHES "^\\[doctest\\]" OR line MATCHES "^=+$")
      continue()
    endif()
    list(APPEND names "${line}")
  endforeach()
  if(names)
    set_tests_properties(${names} PROPERTIES LABELS ${suite})
  endif()
endforeach()
