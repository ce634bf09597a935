# Arguments: -DDECKHAND=binary -DEMULATOR=qemu-... (may be empty) -DDIR=scratch -DSRC=source tree
# A deliberate change of the renderer or the moiré estimator changes the digests: re-record them
# here (x86-64) and check that every cross flavour reproduces them.
set(kDumpSha256 6e4d286eff087d75816d947d6e6b3c60a96dd1d50e756d3f4692f8c8c7d682d5)
set(kPosesSha256 c4700a7f44cb1b1af1df14a480031b2250e9f985975bc7c043976329a923faae)

file(REMOVE_RECURSE ${DIR})
file(MAKE_DIRECTORY ${DIR})
# Same recipe as tools/make-sample.sh (kept in one place there; the script runs the host binary).
execute_process(
  COMMAND ${EMULATOR} ${DECKHAND} render --camera ${SRC}/config/cameras/cam-moire.toml
          --target ${SRC}/config/targets/mt1.toml
          --trajectory ${SRC}/config/samples/mt1-hover.traj.csv --realistic --seed 7
          -o ${DIR}/mt1-hover.yuyv
  RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "render: exit ${rc}: ${err}")
endif()
file(READ ${SRC}/tools/make-sample.sh recipe)
if(NOT recipe MATCHES "--realistic --seed 7")
  message(FATAL_ERROR "tools/make-sample.sh and this test no longer render the same sample")
endif()
execute_process(
  COMMAND ${EMULATOR} ${DECKHAND} replay ${DIR}/mt1-hover.yuyv
          --camera ${SRC}/config/cameras/cam-moire.toml --target ${SRC}/config/targets/mt1.toml
          -c ${SRC}/config/samples/mt1-hover.toml --out ${DIR}/mt1-hover.poses.csv
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
message(STATUS "${out}")
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "replay: exit ${rc}: ${err}")
endif()
if(NOT out MATCHES "pose measured in 60 frames \\(100.0 %\\)")
  message(FATAL_ERROR "replay lost frames of the sample")
endif()
if(NOT out MATCHES "60 frames compared")
  message(FATAL_ERROR "replay did not compare with the sample's .truth.csv")
endif()
# Every position RMSE under 1 mm and every angle RMSE under 0.1° (measured: ~0.2 mm, 0.015°).
string(REGEX MATCH "position RMSE x ([0-9.]+)  y ([0-9.]+)  z ([0-9.]+) mm" _ "${out}")
foreach(v ${CMAKE_MATCH_1} ${CMAKE_MATCH_2} ${CMAKE_MATCH_3})
  if(v GREATER_EQUAL 1.0)
    message(FATAL_ERROR "position RMSE ${v} mm >= 1 mm")
  endif()
endforeach()
string(REGEX MATCH "angle RMSE roll ([0-9.]+)  pitch ([0-9.]+)  yaw ([0-9.]+) deg" _ "${out}")
foreach(v ${CMAKE_MATCH_1} ${CMAKE_MATCH_2} ${CMAKE_MATCH_3})
  if(v GREATER_EQUAL 0.1)
    message(FATAL_ERROR "angle RMSE ${v} deg >= 0.1 deg")
  endif()
endforeach()
file(SHA256 ${DIR}/mt1-hover.yuyv dump)
file(SHA256 ${DIR}/mt1-hover.poses.csv poses)
if(NOT dump STREQUAL kDumpSha256)
  message(FATAL_ERROR "sample dump sha256 ${dump}, expected ${kDumpSha256}: the renderer's bytes differ on this flavour")
endif()
if(NOT poses STREQUAL kPosesSha256)
  message(FATAL_ERROR "pose CSV sha256 ${poses}, expected ${kPosesSha256}: the estimator's output differs on this flavour")
endif()
