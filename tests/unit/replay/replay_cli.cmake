# `deckhand replay` as a user runs it, on the dump test_replay_render leaves behind (fixture):
#   two runs → exit 0 and byte-identical CSVs; a broken .ts.csv → exit 2 and one line naming
#   FILE:LINE; a missing dump → exit 2; --size that does not divide the dump → exit 2;
#   a cut-off dump → exit 2 naming file, frame size and byte count, or with --allow-partial
#   exit 0 and the ignored bytes in the summary; --loop 3 → 3 passes with frame numbers and
#   times continued; nothing on stderr without a terminal, a progress bar on one (`script`
#   gives the run a pty); --plot DIR → two valid PNGs, with truth too.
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

function(replay_out rc_var out_var err_var)
  execute_process(COMMAND ${EMULATOR} ${DECKHAND} replay ${ARGN} --camera ${cam} --target ${tgt}
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  set(${rc_var} ${rc} PARENT_SCOPE)
  set(${out_var} "${out}" PARENT_SCOPE)
  set(${err_var} "${err}" PARENT_SCOPE)
endfunction()

# A dump cut off 1000 bytes into its ninth frame (YUYV 640x480: 614400 bytes a frame); its
# .ts.csv has the cut frame's row, as v4l2-ctl leaves it.
file(COPY_FILE ${DIR}/seq.raw ${DIR}/cli_cut.raw)
execute_process(COMMAND sh -c "head -c 1000 '${DIR}/seq.raw' >> '${DIR}/cli_cut.raw'")
file(READ ${DIR}/seq.raw.ts.csv ts_text)
file(WRITE ${DIR}/cli_cut.raw.ts.csv "${ts_text}9,1300000000\n")
replay_out(rc out err ${DIR}/cli_cut.raw --out ${DIR}/cli_cut.csv)
string(STRIP "${err}" err)
if(NOT rc EQUAL 2 OR NOT err MATCHES "cli_cut.raw: byte offset 4915200: truncated frame 8: 1000 of 614400 bytes" OR err MATCHES "\n")
  message(FATAL_ERROR "cut-off dump without --allow-partial: exit ${rc}, stderr '${err}'")
endif()
replay_out(rc out err ${DIR}/cli_cut.raw --out ${DIR}/cli_cut.csv --allow-partial)
if(NOT rc EQUAL 0 OR NOT out MATCHES "ignored the last 1000 bytes \\(a partial frame of 614400\\)"
   OR NOT out MATCHES "replay: 8 of 8 frames")
  message(FATAL_ERROR "--allow-partial: exit ${rc}, stdout '${out}', stderr '${err}'")
endif()
file(SHA256 ${DIR}/cli_cut.csv h3)
if(NOT h3 STREQUAL h1)
  message(FATAL_ERROR "--allow-partial: the whole frames' CSV differs from the clean dump's")
endif()

# --loop: 3 passes; the dump's frames are 0,1,2,4..8 at 1 s + 33.33 ms x frame, so pass 2 starts
# at frame 9 + 0 and t = 1 s + 9 x 33333333 ns.
replay_out(rc out err ${DIR}/seq.raw --out ${DIR}/cli_loop.csv --loop 3)
if(NOT rc EQUAL 0 OR NOT out MATCHES "replay: 24 of 8 frames" OR NOT out MATCHES "looped the dump 3 times")
  message(FATAL_ERROR "--loop 3: exit ${rc}, stdout '${out}', stderr '${err}'")
endif()
if(NOT err STREQUAL "")
  message(FATAL_ERROR "no terminal: expected nothing on stderr, got '${err}'")
endif()
file(STRINGS ${DIR}/cli_loop.csv rows)
list(LENGTH rows n)
list(GET rows 9 row9)
list(GET rows 24 row24)
if(NOT n EQUAL 25 OR NOT row9 MATCHES "^9,1299999997," OR NOT row24 MATCHES "^26,1866666658,")
  message(FATAL_ERROR "--loop 3: ${n} lines; row 9 '${row9}'; row 24 '${row24}'")
endif()

# A progress bar on a terminal: `script` runs the replay on a pty.
find_program(SCRIPT script)
if(SCRIPT)
  execute_process(COMMAND ${SCRIPT} -qec "${EMULATOR} ${DECKHAND} replay ${DIR}/seq.raw --loop 4 --camera ${cam} --target ${tgt} --out ${DIR}/cli_tty.csv" /dev/null
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0 OR NOT out MATCHES "32/32 frames +[0-9.]+ frames/s +ETA 0:00" OR NOT out MATCHES "\\[#+\\]")
    message(FATAL_ERROR "progress bar on a pty: exit ${rc}, output '${out}'")
  endif()
else()
  message(FATAL_ERROR "script(1) (util-linux) is needed for the progress-bar check")
endif()

# --plot: two PNGs (signature checked); then with a truth file.
file(REMOVE_RECURSE ${DIR}/plots ${DIR}/plots_truth)
replay_out(rc out err ${DIR}/seq.raw --out ${DIR}/cli_plot.csv --plot ${DIR}/plots)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "--plot: exit ${rc}, stdout '${out}', stderr '${err}'")
endif()
set(truth "frame,t_ns,x_m,y_m,z_m,roll_deg,pitch_deg,yaw_deg\n")
foreach(f 0 1 2 4 5 6 7 8)
  string(APPEND truth "${f},0,0.0${f},0,-0.5,1,-1,8${f}\n")
endforeach()
file(WRITE ${DIR}/cli_truth.csv "${truth}")
replay_out(rc out err ${DIR}/seq.raw --out ${DIR}/cli_plot.csv --plot ${DIR}/plots_truth
           --truth ${DIR}/cli_truth.csv)
if(NOT rc EQUAL 0 OR NOT out MATCHES "vs truth")
  message(FATAL_ERROR "--plot with truth: exit ${rc}, stdout '${out}', stderr '${err}'")
endif()
foreach(png plots/position.png plots/attitude.png plots_truth/position.png plots_truth/attitude.png)
  if(NOT EXISTS ${DIR}/${png})
    message(FATAL_ERROR "--plot: ${png} not written")
  endif()
  file(READ ${DIR}/${png} sig LIMIT 8 HEX)
  file(SIZE ${DIR}/${png} size)
  if(NOT sig STREQUAL "89504e470d0a1a0a" OR size LESS 5000)
    message(FATAL_ERROR "--plot: ${png} is not a PNG (signature ${sig}, ${size} bytes)")
  endif()
endforeach()
# No matplotlib for this interpreter: a clear one-line error, exit 1.
execute_process(COMMAND ${CMAKE_COMMAND} -E env DECKHAND_PYTHON=${DIR}/no_such_python
                        ${EMULATOR} ${DECKHAND} replay ${DIR}/seq.raw --camera ${cam} --target ${tgt}
                        --out ${DIR}/cli_plot2.csv --plot ${DIR}/plots2
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 1 OR NOT err MATCHES "--plot: cannot run .*no_such_python.*python3-matplotlib")
  message(FATAL_ERROR "--plot without python: exit ${rc}, stderr '${err}'")
endif()
message(STATUS "deckhand replay CLI: ok")
