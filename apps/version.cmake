# Writes version.cpp with the current git commit; configure_file leaves the file untouched
# (and nothing recompiles) when the commit has not changed.
execute_process(COMMAND git rev-parse --short=12 HEAD WORKING_DIRECTORY ${SRC}
  OUTPUT_VARIABLE SOFTSAND_GIT_COMMIT OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
execute_process(COMMAND git status --porcelain --untracked-files=no WORKING_DIRECTORY ${SRC}
  OUTPUT_VARIABLE dirty OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT SOFTSAND_GIT_COMMIT)
  set(SOFTSAND_GIT_COMMIT "unknown")
elseif(dirty)
  set(SOFTSAND_GIT_COMMIT "${SOFTSAND_GIT_COMMIT}-dirty")
endif()
set(PROJECT_VERSION ${VERSION})
configure_file(${IN} ${OUT} @ONLY)
