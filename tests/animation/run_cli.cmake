# Runs the kobito binary as a user would and checks its exit code and output.
#   cmake -DEXE=kobito -DARGS="keyframes|check|FILE" -DCODE=2 -DEXPECT=regex -P run_cli.cmake
# ARGS separates arguments with '|'; EXPECT is a regular expression the output (stdout and
# stderr together) must match.
string(REPLACE "|" ";" args "${ARGS}")
execute_process(COMMAND ${EXE} ${args} RESULT_VARIABLE code OUTPUT_VARIABLE out ERROR_VARIABLE out)
if(NOT code EQUAL CODE)
  message(FATAL_ERROR "kobito ${args}: exit code ${code}, expected ${CODE}\n${out}")
endif()
if(NOT out MATCHES "${EXPECT}")
  message(FATAL_ERROR "kobito ${args}: output does not match '${EXPECT}':\n${out}")
endif()
