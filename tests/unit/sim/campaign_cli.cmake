# `deckhand sim --runs N` (issue 20) as a user runs it: a 4-run campaign of campaign-mt1 on one
# job and on two → exit 0, the summary printed, and the summary JSON (all but its "timing"
# block, which is the machine's), runs.csv and every run's per-cycle CSV byte-identical between
# the two; the JSON has the issue's fields. Bad combinations → exit 2 and one line, before any
# run: --runs 0, --jobs without --runs, --csv with --runs, --summary-json into a missing
# directory, --run with --runs. `--run 2 --seed 3 --out FILE` flies run 2 of that campaign alone:
# its CSV is byte-identical to the campaign's run-0002.csv.
# Arguments: -DDECKHAND=binary -DEMULATOR (may be empty) -DDIR=work dir -DSRC=source tree
file(REMOVE_RECURSE ${DIR})
file(MAKE_DIRECTORY ${DIR})
set(scenario ${SRC}/config/scenarios/campaign-mt1.toml)
set(runs 4)
foreach(jobs 1 2)
  execute_process(COMMAND ${EMULATOR} ${DECKHAND} sim --scenario ${scenario} --runs ${runs}
                          --jobs ${jobs} --seed 3 --summary-json ${DIR}/j${jobs}.json
                          --csv-dir ${DIR}/csv${jobs}
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "--jobs ${jobs}: exit ${rc}: ${err}")
  endif()
  if(NOT out MATCHES "runs +${runs}\n" OR NOT out MATCHES "touchdown_offset +p50 [0-9.e-]+, p95"
     OR NOT out MATCHES "sim_speed +[0-9.]+ x real time per job"
     OR NOT out MATCHES "summary_json +[^\n]*j${jobs}.json")
    message(FATAL_ERROR "--jobs ${jobs}: summary missing:\n${out}")
  endif()
  file(READ ${DIR}/j${jobs}.json json${jobs})
  string(FIND "${json${jobs}}" "\"timing\"" cut)
  string(SUBSTRING "${json${jobs}}" 0 ${cut} head${jobs})
endforeach()
if(NOT head1 STREQUAL head2)
  message(FATAL_ERROR "the summary differs between --jobs 1 and 2:\n${head1}\n---\n${head2}")
endif()
foreach(field runs landed failsafes crashes not_landed never_locked blind_s touchdown_offset_m
              touchdown_speed_m_s touchdown_tilt_deg time_to_land_s sim_speed_x)
  if(NOT json1 MATCHES "\"${field}\": ")
    message(FATAL_ERROR "summary JSON lacks ${field}:\n${json1}")
  endif()
endforeach()
if(NOT json1 MATCHES "\"touchdown_offset_m\": {\"p50\": [0-9.e-]+, \"p95\": [0-9.e-]+, \"max\": "
   OR NOT json1 MATCHES "\"runs\": ${runs},")
  message(FATAL_ERROR "summary JSON malformed:\n${json1}")
endif()
file(GLOB csvs RELATIVE ${DIR}/csv1 ${DIR}/csv1/*.csv)
list(LENGTH csvs n)
math(EXPR want "${runs} + 1")
if(NOT n EQUAL want)
  message(FATAL_ERROR "${n} CSVs in --csv-dir, expected ${want} (runs.csv and one per run)")
endif()
foreach(csv ${csvs})
  file(SHA256 ${DIR}/csv1/${csv} h1)
  file(SHA256 ${DIR}/csv2/${csv} h2)
  if(NOT h1 STREQUAL h2)
    message(FATAL_ERROR "${csv} differs between --jobs 1 and 2")
  endif()
endforeach()
file(STRINGS ${DIR}/csv1/runs.csv rows)
list(LENGTH rows n)
if(NOT n EQUAL want)
  message(FATAL_ERROR "runs.csv has ${n} lines, expected ${want}")
endif()

# One run of the campaign alone (a failed run re-flown with --out / --plot).
execute_process(COMMAND ${EMULATOR} ${DECKHAND} sim --scenario ${scenario} --seed 3 --run 2
                        --out ${DIR}/run2.csv
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0 OR NOT out MATCHES "campaign run +2 of seed 3 \\(run seed [0-9]+\\)")
  message(FATAL_ERROR "--run 2: exit ${rc}:\n${out}${err}")
endif()
file(SHA256 ${DIR}/run2.csv h_alone)
file(SHA256 ${DIR}/csv1/run-0002.csv h_campaign)
if(NOT h_alone STREQUAL h_campaign)
  message(FATAL_ERROR "--run 2 flew a different flight from the campaign's run-0002.csv")
endif()

# Refused before any work, one line each.
foreach(case "--runs 0|--runs" "--jobs 2|--jobs needs --runs"
             "--runs 2 --out ${DIR}/x.csv|--csv-dir"
             "--runs 2 --summary-json ${DIR}/no_such_dir/s.json|--summary-json: .*no_such_dir"
             "--runs 2 --run 1|--run K flies one run")
  string(REPLACE "|" ";" parts "${case}")
  list(GET parts 0 args)
  list(GET parts 1 want)
  separate_arguments(args)
  execute_process(COMMAND ${EMULATOR} ${DECKHAND} sim --scenario ${scenario} ${args}
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  string(STRIP "${err}" err)
  if(NOT rc EQUAL 2 OR NOT err MATCHES "${want}" OR err MATCHES "\n")
    message(FATAL_ERROR "'${args}': exit ${rc}, stderr '${err}' (want '${want}')")
  endif()
endforeach()
