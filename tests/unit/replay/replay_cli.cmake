# `deckhand replay` as a user runs it, on the dump test_replay_render leaves behind (fixture):
#   two runs → exit 0 and byte-identical CSVs; a broken .ts.csv → exit 2 and one line naming
#   FILE:LINE; a missing dump → exit 2; --size that does not divide the dump → exit 2.
# Arguments: -DDECKHAND=binary -DEMULATOR=qemu (cross flavours, may be empty) -DDIR=fixture
#            -DSRC=source tree
set(cam ${SRC}/config/cameras/cam-moire.toml)
set(tgt ${SRC}/config/targets/mt1.toml)

function(replay rc_var err_var)
  execute_process(COMMAND ${EMULATOR} ${DECKHAND} replay ${ARGN} --camera ${cam} --target ${tgt}
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  set(${rc_var} ${rc} PARENT_SCOPE)
  set(${err_var} "${err}" PARENT_SCOPE)
endfunction()

if(NOT EXISTS ${DIR}/seq.raw)
  message(FATAL_ERROR "${DIR}/seq.raw missing: test_replay_render makes it (fixture)")
endif()

replay(rc err ${DIR}/seq.raw --out ${DIR}/cli_1.csv)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "good dump: exit ${rc}: ${err}")
endif()
replay(rc err ${DIR}/seq.raw --out ${DIR}/cli_2.csv)
file(SHA256 ${DIR}/cli_1.csv h1)
file(SHA256 ${DIR}/cli_2.csv h2)
if(NOT h1 STREQUAL h2)
  message(FATAL_ERROR "two runs on the same input differ")
endif()

file(COPY_FILE ${DIR}/seq.raw ${DIR}/cli_bad.raw)
file(WRITE ${DIR}/cli_bad.raw.ts.csv "frame,t_ns\n0,10\n1,20\n1,30\n")
replay(rc err ${DIR}/cli_bad.raw --out ${DIR}/cli_bad.csv)
string(STRIP "${err}" err)
if(NOT rc EQUAL 2 OR NOT err MATCHES "^deckhand replay: .*cli_bad.raw.ts.csv:4: frame 1 does not follow frame 1" OR err MATCHES "\n")
  message(FATAL_ERROR "broken .ts.csv: exit ${rc}, stderr '${err}'")
endif()
file(STRINGS ${DIR}/cli_bad.csv rows)
list(LENGTH rows n)
if(NOT n EQUAL 3)
  message(FATAL_ERROR "broken .ts.csv: expected header + 2 good rows, got ${n} lines")
endif()

replay(rc err ${DIR}/does_not_exist.raw --out ${DIR}/cli_none.csv)
if(NOT rc EQUAL 2 OR NOT err MATCHES "does_not_exist.raw: cannot open")
  message(FATAL_ERROR "missing dump: exit ${rc}, stderr '${err}'")
endif()

replay(rc err ${DIR}/seq.raw --out ${DIR}/cli_size.csv --size 700x480)
if(NOT rc EQUAL 2 OR NOT err MATCHES "byte offset")
  message(FATAL_ERROR "--size 700x480: exit ${rc}, stderr '${err}'")
endif()
message(STATUS "deckhand replay CLI: ok")
