# Writes OUTPUT, a header defining VANTAGE_GIT_REVISION: the short commit of SOURCE_DIR's checkout, "-dirty" when
# tracked files differ from it, or "" outside a git checkout. Run at every build (the vantage_git_revision target);
# the file is rewritten only when the text changes, so that run_record.cpp recompiles only then.
execute_process(COMMAND git -C "${SOURCE_DIR}" describe --always --dirty --abbrev=7 --exclude=*
                OUTPUT_VARIABLE revision OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET RESULT_VARIABLE status)
if(NOT status EQUAL 0)
  set(revision "")
endif()
set(text "// Written by cmake/GitRevision.cmake at every build.\n#define VANTAGE_GIT_REVISION \"${revision}\"\n")
set(old "")
if(EXISTS "${OUTPUT}")
  file(READ "${OUTPUT}" old)
endif()
if(NOT old STREQUAL text)
  file(WRITE "${OUTPUT}" "${text}")
endif()
