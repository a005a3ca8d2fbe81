# Runs the crash writer under mpiexec (it must die from SIGKILL), then checks what it left.
# -DMPIEXEC=... -DTOOL=... -DFOLDER=... -DMODE=between|during -DRANKS=n
file(REMOVE_RECURSE ${FOLDER})
execute_process(COMMAND ${MPIEXEC} -n ${RANKS} --oversubscribe ${TOOL} write ${FOLDER} ${MODE}
                RESULT_VARIABLE written OUTPUT_QUIET ERROR_QUIET)
if(written EQUAL 0)
  message(FATAL_ERROR "the writer exited normally instead of being killed")
endif()
execute_process(COMMAND ${TOOL} check ${FOLDER} ${MODE} ${RANKS} RESULT_VARIABLE checked)
if(NOT checked EQUAL 0)
  message(FATAL_ERROR "the files of the killed run are not readable as required")
endif()
