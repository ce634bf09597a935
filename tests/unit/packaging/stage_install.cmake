cmake_minimum_required(VERSION 3.25)
# cmake --install into STAGE (as DESTDIR) and check every path the package promises is there.
file(REMOVE_RECURSE ${STAGE})
execute_process(COMMAND ${CMAKE_COMMAND} -E env DESTDIR=${STAGE}
                        ${CMAKE_COMMAND} --install ${BIN} --prefix /usr
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE out)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "cmake --install ${BIN} failed (${rc}):\n${out}")
endif()
set(missing "")
foreach(p usr/bin/deckhand lib/systemd/system/deckhand.service etc/deckhand/deckhand.toml
          etc/deckhand/cameras/cam-moire.toml etc/deckhand/targets/mt1.toml
          etc/deckhand/targets/h1.toml lib/udev/rules.d/60-deckhand-gpio.rules
          usr/share/doc/deckhand/copyright usr/share/doc/deckhand/changelog.gz
          usr/share/man/man1/deckhand.1.gz usr/share/lintian/overrides/deckhand)
  if(NOT EXISTS ${STAGE}/${p})
    string(APPEND missing "  /${p}\n")
  endif()
endforeach()
if(missing)
  message(FATAL_ERROR "not installed:\n${missing}")
endif()
# deckhand.toml names its camera model relative to itself; it must resolve in the tree.
file(STRINGS ${STAGE}/etc/deckhand/deckhand.toml models REGEX "^model *= *\"")
foreach(m IN LISTS models)
  string(REGEX REPLACE "^model *= *\"([^\"]*)\".*" "\\1" rel "${m}")
  if(NOT EXISTS ${STAGE}/etc/deckhand/${rel})
    message(FATAL_ERROR "deckhand.toml names model '${rel}', not installed in /etc/deckhand")
  endif()
endforeach()
message(STATUS "staged install: ok")
