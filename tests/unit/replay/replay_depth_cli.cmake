# The range camera from the command line (issue 11): `deckhand render --depth-camera` writes
# FILE.depth and FILE.depth.ts.csv beside the H-1 dump, `deckhand replay --depth` turns them into
# DECK.csv (one row per depth frame, a plane in each) and names it in the summary; --depth
# without --depth-camera, and a main camera's file given as the depth camera, exit 2 with one
# line naming the problem.
# Arguments: -DDECKHAND=binary -DEMULATOR=qemu (cross flavours, may be empty) -DDIR=work dir
#            -DSRC=source tree
set(cam ${SRC}/config/cameras/cam-pelican.toml)
set(tgt ${SRC}/config/targets/h1.toml)
set(tof ${SRC}/config/cameras/tof-pmd-165x120.toml)
file(MAKE_DIRECTORY ${DIR})
file(WRITE ${DIR}/traj.csv "frame,t_ns,x_m,y_m,z_m,roll_deg,pitch_deg,yaw_deg\n"
     "0,0,0.02,-0.01,-1.4,2.0,-1.0,20\n1,33333333,0.02,-0.01,-1.3,3.0,-2.0,20\n"
     "2,66666667,0.02,-0.01,-1.2,4.0,-3.0,20\n")
execute_process(COMMAND ${EMULATOR} ${DECKHAND} render --camera ${cam} --target ${tgt}
                        --trajectory ${DIR}/traj.csv --out ${DIR}/deck.raw --depth-camera ${tof}
                RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "render --depth-camera: exit ${rc}: ${err}")
endif()
if(NOT err MATCHES "depth 165x120 Y16 -> .*deck.raw.depth")
  message(FATAL_ERROR "render did not report the depth dump: ${err}")
endif()
file(SIZE ${DIR}/deck.raw.depth bytes)
math(EXPR want "3 * 165 * 120 * 2")
if(NOT bytes EQUAL want)
  message(FATAL_ERROR "deck.raw.depth is ${bytes} bytes, want ${want}")
endif()

execute_process(COMMAND ${EMULATOR} ${DECKHAND} replay ${DIR}/deck.raw --camera ${cam}
                        --target ${tgt} --out ${DIR}/deck_poses.csv --depth ${DIR}/deck.raw.depth
                        --depth-camera ${tof}
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "replay --depth: exit ${rc}: ${err}")
endif()
if(NOT out MATCHES "deck: 3 of 3 depth frames \\(165x120 Y16\\), plane in 3 \\(100.0 %\\)"
   OR NOT out MATCHES "wrote .*deck_poses.deck.csv")
  message(FATAL_ERROR "replay --depth summary: ${out}")
endif()
file(STRINGS ${DIR}/deck_poses.deck.csv rows)
list(LENGTH rows n)
if(NOT n EQUAL 4)
  message(FATAL_ERROR "deck csv has ${n} lines, want a header and 3 rows")
endif()
list(GET rows 3 last)
if(NOT last MATCHES "^2,66666667,ok,")
  message(FATAL_ERROR "deck csv last row: ${last}")
endif()

execute_process(COMMAND ${EMULATOR} ${DECKHAND} replay ${DIR}/deck.raw --camera ${cam}
                        --target ${tgt} --out ${DIR}/x.csv --depth ${DIR}/deck.raw.depth
                RESULT_VARIABLE rc ERROR_VARIABLE err)
string(STRIP "${err}" err)
if(NOT rc EQUAL 2 OR NOT err MATCHES "--depth needs --depth-camera" OR err MATCHES "\n")
  message(FATAL_ERROR "--depth without --depth-camera: exit ${rc}, stderr '${err}'")
endif()
execute_process(COMMAND ${EMULATOR} ${DECKHAND} replay ${DIR}/deck.raw --camera ${cam}
                        --target ${tgt} --out ${DIR}/x.csv --depth ${DIR}/deck.raw.depth
                        --depth-camera ${cam}
                RESULT_VARIABLE rc ERROR_VARIABLE err)
string(STRIP "${err}" err)
if(NOT rc EQUAL 2 OR NOT err MATCHES "cam-pelican.toml" OR NOT err MATCHES "pixel_format")
  message(FATAL_ERROR "a main camera as the depth camera: exit ${rc}, stderr '${err}'")
endif()
